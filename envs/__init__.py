"""MuJoCo harness for handlegrasp (see envs/README or DESIGN §4)."""
