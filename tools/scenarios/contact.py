"""Collisions (player-player, player-ball, post) and tackles in many directions (noise off)."""

CLIENTS = [("T", "(init (version 15))"), ("L1", "(init Left (version 15))"),
           ("L2", "(init Left (version 15))"), ("R1", "(init Right (version 15))"),
           ("R2", "(init Right (version 15))")]
SETUP = 2
CYCLES = 140
HEADER = ["server::tackle_exponent=100 (a tackle within reach succeeds): L1 and R1 run into each",
          "other, L2 runs onto a ball, a ball is kicked onto the post; tackles by R2 and L2 at",
          "directions -180..180 with the ball placed in and out of reach; foul tackles."]

SCRIPT = [
    ("S1", "T", "(move (player Left 1) -20 0 0)"),
    ("S1", "T", "(move (player Right 1) -16 0.2 180)"),
    ("S1", "T", "(move (player Left 2) 0 10 -90)"),
    ("S1", "T", "(move (player Right 2) 20 -10 45)"),
    ("S1", "T", "(move (ball) 0 6)"),
    ("S2", "T", "(look)"),
    (0, "T", "(change_mode play_on)"),
]
for n in range(1, 9):
    SCRIPT.append((n, "L1", "(dash 100)"))
    SCRIPT.append((n, "R1", "(dash 100)"))
    SCRIPT.append((n, "L2", "(dash 70)"))
SCRIPT.append((9, "L2", "(kick 50 120)"))
SCRIPT.append((10, "T", "(move (player Left 1) -20 0 0)"))
SCRIPT.append((10, "T", "(move (player Right 1) -19.2 0.5 -150 -0.4 0)"))
SCRIPT.append((11, "L1", "(dash 100 20)"))
SCRIPT.append((12, "L1", "(dash 100 20)"))
# tackles: the ball placed around R2 (20, -10, body 45) then a tackle in a given direction
TACKLE = [0, 30, -30, 60, -60, 90, -90, 120, -120, 150, -150, 180, 45, -45, 15, -15, 170, -170]
SPOTS = [(20.8, -9.4), (21.3, -9.0), (19.5, -10.6), (21.5, -10.1), (20.2, -8.9), (22.5, -7.5),
         (20.0, -11.5), (19.1, -9.9), (20.9, -10.0)]
n = 15
for i, d in enumerate(TACKLE):
    x, y = SPOTS[i % len(SPOTS)]
    SCRIPT.append((n, "T", f"(move (ball) {x} {y})"))
    SCRIPT.append((n, "T", f"(move (player Right 2) 20 -10 {45 + 10 * i})"))
    SCRIPT.append((n + 1, "R2", f"(tackle {d}{' on' if i % 5 == 4 else ''})"))
    n += 3 if i % 3 else 12  # a failed tackle freezes the player for tackle_cycles
# post: the ball rolled fast at the right goal post, L2 standing in its way afterwards
SCRIPT.append((120, "T", "(move (ball) 45 -7 0 2.5 0)"))
SCRIPT.append((125, "T", "(move (player Left 2) 30 4 180)"))
SCRIPT.append((125, "T", "(move (ball) 34 4.05 0 -2.0 0)"))
SCRIPT.append((130, "L2", "(tackle -170)"))
SCRIPT.append((131, "T", "(move (player Left 1) 31 3 0 1.0 0.1)"))
