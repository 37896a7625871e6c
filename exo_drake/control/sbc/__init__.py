"""The Shared-Body Controller (Sec. V): the LP of eqs. 30-44 and its system.

- `lp`: SharedBodyLP, the weighted LP (MathematicalProgram, Clp) and its
  per-tick rows; `lexicographic`: the priorities solved level by level.
- `kernel`: the per-tick rows and the warm start's vertex, compiled.
- `model`: the controller's own MultibodyPlant and the reaction map.
- `jacobian`: the LP's outputs differentiated on a held basis.
- `clp_warm`: Clp kept warm between ticks (cylp).
- `system`: SharedBodyController, the LeafSystem.
"""
