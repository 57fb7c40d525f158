"""Physical constants (SI units)."""

G = 9.81  # gravitational acceleration, m/s^2
MUSCLE_EFFICIENCY_SEED = 0.15  # report eq. 20: mechanical / metabolic energy
NEGATIVE_WORK_EFFICIENCY = 1.2  # Margaria: metabolic cost of negative work = |W-| / 1.2
