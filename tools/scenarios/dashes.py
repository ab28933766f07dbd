"""Every dash direction at several powers, from several body angles (synchronous, noise off)."""

CLIENTS = [("T", "(init (version 15))"), ("L1", "(init Left (version 15))"),
           ("L2", "(init Left (version 15))"), ("R1", "(init Right (version 15))")]
SETUP = 2
DIRS = [-180, -157.5, -135, -112.5, -90, -67.5, -45, -22.5, 0, 22.5, 45, 67.5, 90, 112.5, 135,
        157.5, 180, 7, -13, 33.6, -81.3, 99.9, -170.1, 10, -10, 5]
POWERS = [100, 60, -50, 30, -100, 80]
CYCLES = 4 * len(DIRS) + 6
HEADER = ["L1 dashes in every direction of DIRS, one direction per 4 cycles (3 dashes, then the",
          "trainer puts it back with a new body angle); L2 the same with other powers; R1 dashes",
          "backwards and sideways. Directions are rounded by rcssserver to dash_angle_step (1 deg)."]
BODIES = [0, 33.3, -71.9, 180, 123.4, -5.5, 90, -135]

SCRIPT = [
    ("S1", "T", "(move (player Left 1) -30 -10 0)"),
    ("S1", "T", "(move (player Left 2) -30 10 45)"),
    ("S1", "T", "(move (player Right 1) 20 0 -120)"),
    ("S1", "T", "(move (ball) 0 30)"),
    ("S2", "T", "(look)"),
    (0, "T", "(change_mode play_on)"),
]
for i, d in enumerate(DIRS):
    for k in range(3):
        n = 4 * i + k + 1
        SCRIPT.append((n, "L1", f"(dash 100 {d})"))
        SCRIPT.append((n, "L2", f"(dash {POWERS[(i + k) % len(POWERS)]} {d})"))
        SCRIPT.append((n, "R1", f"(dash {POWERS[(i * 3 + k) % len(POWERS)]} {-d})"))
    n = 4 * i + 4
    b = BODIES[i % len(BODIES)]
    SCRIPT.append((n, "T", f"(move (player Left 1) -30 -10 {b})"))
    SCRIPT.append((n, "T", f"(move (player Left 2) -30 10 {-b})"))
    SCRIPT.append((n, "R1", f"(turn {b / 2})"))
