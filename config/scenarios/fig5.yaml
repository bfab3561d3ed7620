# The paper's Fig. 5: the person stands still; commands quantized to Table I's ε with the robust
# law (17)-(18) on; V_h taken as zero, law (22), as in the paper's experiment.
extends: ../sim.yaml
robot: fig5
duration: 30.0
components:
  quantizer_robust_law:
    mode: robust
    wheel_step: 0.01        # m/s, ε_l = ε_r (Table I: 1 cm/s)
    tilt_step: 0.028        # rad/s, ε_t (Table I)
