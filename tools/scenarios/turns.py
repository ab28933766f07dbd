"""Long turn and turn_neck sequences, standing and while moving (synchronous, noise off)."""

CLIENTS = [("T", "(init (version 15))"), ("M", "(dispinit version 5)"),
           ("L1", "(init Left (version 15))"), ("L2", "(init Left (version 15))"),
           ("R1", "(init Right (version 15))")]
SETUP = 2
CYCLES = 120
HEADER = ["L1 stands and turns its neck and body every cycle; L2 dashes and turns (inertia);",
          "R1 faces them with its neck turned, so the sees show body and head directions;",
          "a v5 monitor records every show."]

NECK = [-90, 45, 120, -180, 30, 17.5, -33.3, 90, -7, 64, 180, -45.7, 12.25, 0.1, -0.1, 89.9,
        -89.9, 33.6, -66.6, 7, 11, -13, 29, 47.5, -95, 75, -3.3, 60, -60, 1]
TURN = [30, -45, 77.7, 180, -180, 200, 12.34, -0.5, 99, -123.4, 5, 45, -30, 60, 90, 1.5, -179,
        179, 33.3, -77, 150, -150, 13, 17, -19, 23, 110, -110, 0.25, 3]
L2_DASH = [(100, 0), (80, 30), (100, -45), (60, 90), (100, 135), (70, -170), (100, 180),
           (50, -90), (100, 22.5), (90, -67.5)]

SCRIPT = [
    ("S1", "T", "(move (player Left 1) -20 0 0)"),
    ("S1", "T", "(move (player Left 2) -15 5 33.3)"),
    ("S1", "T", "(move (player Right 1) -5 -3 171.9)"),
    ("S1", "T", "(move (ball) -18 -4)"),
    ("S2", "T", "(look)"),
    (0, "T", "(change_mode play_on)"),
]
for n in range(1, CYCLES + 1):
    SCRIPT.append((n, "L1", f"(turn_neck {NECK[n % len(NECK)]})"))
    if n % 3:
        SCRIPT.append((n, "L1", f"(turn {TURN[n % len(TURN)]})"))
    if n % 4 == 0:
        p, d = L2_DASH[(n // 4) % len(L2_DASH)]
        SCRIPT.append((n, "L2", f"(turn {TURN[(n * 7) % len(TURN)]})" if n % 8 == 0
                       else f"(dash {p} {d})"))
    else:
        p, d = L2_DASH[n % len(L2_DASH)]
        SCRIPT.append((n, "L2", f"(dash {p} {d})"))
    SCRIPT.append((n, "L2", f"(turn_neck {NECK[(n * 3) % len(NECK)]})"))
    if n % 5 == 0:
        SCRIPT.append((n, "R1", f"(turn_neck {NECK[(n * 7) % len(NECK)]})"))
    if n % 10 == 3:
        SCRIPT.append((n, "R1", f"(turn {TURN[(n * 11) % len(TURN)]})"))
    if n == 42:  # (not in a cycle where L2 turns: the order of the two would be a race)
        SCRIPT.append((n, "T", "(move (player Left 2) -15 5 -97.7 0.3 -0.2)"))
    if n == 82:
        SCRIPT.append((n, "T", "(move (player Left 2) -12 2 145.2)"))
