"""Markdown table of collisions.py's rows. Usage: python collision_table.py collisions.jsonl"""
import json
import sys

SUITES = ["train", "unseen", "unseen-large"]
MOVES = ("blind", "seen", "clipped", "turned_in")
CONTACTS = ("contact_corner", "contact_front", "contact_side", "contact_rear", "contact_wall")
rows = [json.loads(line) for line in open(sys.argv[1])]
print("| seed | suite | success / time limit / collision | collisions by move: blind / seen / clipped (turned in) "
      "| contact: front corner (turned toward it) / front edge / side / rear / wall | colliding move: turn deg / translation m "
      "/ nearest reading m / move index (medians) |")
print("|---" * 6 + "|")
total = {s: dict.fromkeys(("success", "time limit") + MOVES + CONTACTS + ("corner_turned_toward",), 0) for s in SUITES}


def cells(c: dict) -> list[str]:
    collisions = c["blind"] + c["seen"] + c["clipped"]
    return [f"{c['success']} / {c['time limit']} / {collisions}",
            f"{c['blind']} / {c['seen']} / {c['clipped']} ({c['turned_in']})",
            f"{c['contact_corner']} ({c['corner_turned_toward']}) / " + " / ".join(str(c[k]) for k in CONTACTS[1:])]


for r in rows:
    for s in SUITES:
        c = r[s]
        for k in total[s]:
            total[s][k] += c[k]
        hit = " / ".join("-" if c[k] is None else f"{c[k]:g}"
                         for k in ("hit_turn_deg", "hit_translate", "hit_nearest", "hit_move"))
        print(f"| {r.get('seed', r.get('run'))} | {s} | " + " | ".join(cells(c)) + f" | {hit} |")
for s in SUITES:
    print(f"| **all** | {s} | " + " | ".join(cells(total[s])) + " | |")
