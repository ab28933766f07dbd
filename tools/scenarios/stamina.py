"""The stamina capacity running out (a small stamina_capacity), with fullstate (noise off)."""

CLIENTS = [("T", "(init (version 15))"), ("L1", "(init Left (version 15))"),
           ("L2", "(init Left (version 15))"), ("R1", "(init Right (version 15))")]
SETUP = 2
CYCLES = 150
HEADER = ["server::stamina_capacity=1500 so that L1 (dash 100 every cycle, turning now and then)",
          "spends its capacity within the capture; L2 dashes 80 in changing directions; R1",
          "dashes 100 backwards; the left side gets fullstate (stamina, effort, recovery,",
          "capacity). At 100 the trainer sends (recover) and the dashes go on."]

SCRIPT = [
    ("S1", "T", "(move (player Left 1) -40 -20 10)"),
    ("S1", "T", "(move (player Left 2) -40 20 -10)"),
    ("S1", "T", "(move (player Right 1) 40 0 0)"),
    ("S1", "T", "(move (ball) 0 30)"),
    ("S2", "T", "(look)"),
    (0, "T", "(change_mode play_on)"),
]
for n in range(1, CYCLES + 1):
    SCRIPT.append((n, "L1", "(turn 37)" if n % 17 == 0 else f"(dash 100 {(n % 5) * 9 - 18})"))
    SCRIPT.append((n, "L2", f"(dash 80 {(n * 13) % 360 - 180})"))
    SCRIPT.append((n, "R1", "(dash -100)" if n % 23 else "(turn -45)"))
    if n % 11 == 0:
        SCRIPT.append((n, "L1", f"(turn_neck {(n % 7) * 20 - 60})"))
    if n == 100:
        SCRIPT.append((n, "T", "(recover)"))
    if n == 60:
        SCRIPT.append((n, "T", "(move (player Left 1) -40 -20 10)"))
        SCRIPT.append((n, "T", "(move (player Right 1) 40 0 0)"))
