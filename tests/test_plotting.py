"""The stability-map plot of exo_drake.frequency.plotting: what it draws on
the axes it is given."""

import matplotlib.pyplot as plt
import numpy as np

from exo_drake.frequency.plotting import plot_stability_map


def test_stability_map_clips_masks_and_draws_the_limit():
    bandwidths = np.geomspace(0.3, 30.0, 6)
    stiffnesses = np.geomspace(100.0, 400.0, 4)
    # Margin falling with bandwidth; unstable (-inf) and not applicable (NaN)
    # corners.
    margins = 80.0 - 30.0 * np.log(bandwidths)[None, :] + 0.0 * stiffnesses[:, None]
    margins[0, -1] = -np.inf
    margins[-1, 0] = np.nan
    fig, ax = plt.subplots()
    drawn = plot_stability_map(
        bandwidths, stiffnesses, margins, ax=ax, ylabel="k", title="map"
    )
    shown = drawn.mesh.get_array()
    assert shown.max() == 60.0 and shown.min() == -60.0  # clipped; -inf is red
    assert np.ma.count_masked(shown) == 1  # the NaN
    assert drawn.contour is not None and drawn.colorbar is not None
    assert ax.get_xscale() == ax.get_yscale() == "log"
    assert ax.get_title() == "map" and ax.get_ylabel() == "k"
    # A map that never crosses 0 has no limit line; no colour bar on request.
    _, ax2 = plt.subplots()
    drawn = plot_stability_map(
        bandwidths, stiffnesses, np.full((4, 6), 20.0), ax=ax2, colorbar=False
    )
    assert drawn.contour is None and drawn.colorbar is None
    plt.close("all")
