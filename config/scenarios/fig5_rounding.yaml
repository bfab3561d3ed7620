# Fig. 5's set-up with plain rounding instead of the robust law, for comparison.
extends: fig5.yaml
robot: fig5_rounding
components:
  quantizer_robust_law:
    mode: round
