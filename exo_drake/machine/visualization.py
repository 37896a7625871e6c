"""Meshcat markers for the replays: centres of pressure (paper Figs. 9-10).

The contact forces themselves are drawn by Drake's ContactVisualizer; this
adds the operator's centre of pressure (from the insoles) and each foot's
ground-reaction centre of pressure.
"""

import numpy as np
from pydrake.geometry import Rgba, Sphere
from pydrake.math import RigidTransform
from pydrake.systems.framework import LeafSystem

__all__ = ["AddCopMarkers", "CopMarkers"]

#: Below this normal force (N) a foot has no centre of pressure to draw.
_MIN_FORCE = 5.0


class CopMarkers(LeafSystem):
    """Spheres at the centres of pressure, published (and recorded).

    .. pydrake_system::

        name: CopMarkers
        input_ports:
        - human_cop_W
        - foot_contact_forces_W
        - foot_cops_W

    human_cop_W: the operator's COP estimate (red; m, world); foot_cops_W:
    each foot's ground-reaction COP (blue), hidden while that foot's normal
    force (N) is under 5 N.
    """

    def __init__(self, meshcat, publish_period=1.0 / 32, prefix="centres_of_pressure"):
        super().__init__()
        self._meshcat = meshcat
        self._paths = {
            "operator": f"{prefix}/operator",
            "left": f"{prefix}/left_foot",
            "right": f"{prefix}/right_foot",
        }
        colours = {
            "operator": Rgba(1.0, 0.1, 0.1, 1.0),
            "left": Rgba(0.1, 0.3, 1.0, 0.8),
            "right": Rgba(0.1, 0.3, 1.0, 0.8),
        }
        for key, path in self._paths.items():
            meshcat.SetObject(path, Sphere(0.015), colours[key])
        self._cop = self.DeclareVectorInputPort("human_cop_W", 3)
        self._grf = self.DeclareVectorInputPort("foot_contact_forces_W", 6)
        self._foot_cops = self.DeclareVectorInputPort("foot_cops_W", 6)
        self.DeclarePeriodicPublishEvent(publish_period, 0.0, self._Publish)

    def _Publish(self, context):
        t = context.get_time()
        cop = self._cop.Eval(context)
        self._meshcat.SetTransform(
            self._paths["operator"], RigidTransform(np.asarray(cop)), t
        )
        grf = self._grf.Eval(context)
        cops = self._foot_cops.Eval(context)
        for i, side in enumerate(("left", "right")):
            path = self._paths[side]
            self._meshcat.SetTransform(path, RigidTransform(cops[3 * i : 3 * i + 3]), t)
            loaded = bool(grf[3 * i + 2] > _MIN_FORCE)
            self._meshcat.SetProperty(path, "visible", loaded, t)


def AddCopMarkers(builder, meshcat, ports):
    """Adds CopMarkers fed from `ports` (input name -> output port);
    returns it."""
    markers = builder.AddNamedSystem("cop_markers", CopMarkers(meshcat))
    for name, port in ports.items():
        builder.Connect(port, markers.GetInputPort(name))
    return markers
