# The stiffness controller's loss-aware mode, for `vts demo --params` or `vts up --params`
# (with config/scenarios/loss_aware_3hz.yaml: docs/nodes.md#scenarios).
/**:
  ros__parameters:
    mode: loss_aware
