# exo_s8 (8 joints) in the VI-D.4 setting: amplification alpha0 = 3 on the
# sagittal axes with the 11 kg payload, at the bandwidth exo_s8's own
# `exo-drake linearize --scenario exo_s8_d4.yaml` recommends (BANDWIDTH).
# TAMSI contact: see exo_s8_d1.yaml.
plant:
  exoskeleton: package://exo_drake_models/exo_s8.yaml
  multibody:
    discrete_contact_approximation: tamsi
  payload_attached: true
controller:
  enabled: true
  alpha0: 3.0
  bandwidth: 0.8
  amplified_axes: [ty, fx, fz]
simulation:
  duration: 8.0
