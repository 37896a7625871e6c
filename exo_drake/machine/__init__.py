"""The machine: the exoskeleton plant and its ground and payload, the
actuators' imperfection eta(s), the sensors (hip F/T, FSR insoles) and the
replay markers. Depends only on exo_drake.math and the models."""
