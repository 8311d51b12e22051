"""Design-time tools of seed 002 (spinning airframe autopilots): LTI analysis, gain design, float references, in-process closed loop."""
