"""The tables of docs/results.md's eighteenth-session probes, from the rows in this folder:
python docs/results/refinement-probes-eighteenth/mkdoc.py"""
import csv, json, os, numpy as np
HERE = os.path.dirname(os.path.abspath(__file__))
R = os.path.join(HERE, "..", "generalization-refinement") + os.sep


def rows_of(name):
    path = os.path.join(HERE, name)
    if not os.path.exists(path):
        return {}
    return {r["seed"]: r for r in (json.loads(line) for line in open(path) if line.strip())}

def stored(schedule):
    P = {}
    for f in [R + f"ugv-{schedule}-75-generations-third-final-mean.csv", R + f"ugv-{schedule}-75-generations-third-final-mean-seeds5-9.csv"]:
        for r in csv.DictReader(open(f)):
            P[int(r["seed"])] = [float(r["train_success"]), float(r["unseen_success"]), float(r["unseen_large_success"])]
    return P
P = stored("dual"); PS = stored("single")
E = rows_of("more-layouts.jsonl")
SO = rows_of("soups.jsonl")
ST = rows_of("streams-single.jsonl")
f2 = lambda v: " / ".join(f"{x:.2f}" for x in v)
def pm(d):
    d = np.asarray(d); m = d.mean(0); se = d.std(0, ddof=1) / np.sqrt(len(d))
    return ", ".join(f"{a:+.2f} +- {b:.2f}" for a, b in zip(m, se))
out = []
S = sorted(E)
rows = []
for s in S:
    r = E[s]
    rows.append(f"| {s} | {f2(r['start'])} | {f2(P[s])} | {f2(r['Y'])} | {f2(r['D'])} | {f2(r['E'])} | {r['Y_iters']} / {r['D_iters']} / {r['E_iters']} |")
A = lambda k: np.array([E[s][k] for s in S])
Pa = np.array([P[s] for s in S])
means = {k: A(k).mean(0) for k in ("start", "Y", "D", "E")}
rows.append(f"| **mean** | **{f2(means['start'])}** | **{f2(Pa.mean(0))}** | **{f2(means['Y'])}** | **{f2(means['D'])}** | **{f2(means['E'])}** | |")
print("\n".join(rows))
print("E-Y", pm(A("E") - A("Y")), "| E-P", pm(A("E") - Pa), "| D-Y", pm(A("D") - A("Y")), "| Y-P", pm(A("Y") - Pa))
# soups and streams (dual)
S2 = sorted(SO)
st = {s: [P[s], E[s]["Y"], SO[s]["Y1"], SO[s]["Y2"]] for s in S2}
refavg = np.array([np.mean(st[s], axis=0) for s in S2])
print("dual seeds", S2)
srows = []
for s in S2:
    u = [x[2] for x in st[s]]
    srows.append(f"| {s} | {f2(np.mean(st[s], axis=0))} | {min(u):.2f}-{max(u):.2f} | {f2(SO[s]['H1'])}, {f2(SO[s]['H2'])} | {f2(SO[s]['SH'])} | {f2(SO[s]['SF'])} |")
B = lambda k: np.array([SO[s][k] for s in S2])
srows.append(f"| **mean** | **{f2(refavg.mean(0))}** | | {f2(((B('H1') + B('H2')) / 2).mean(0))} | **{f2(B('SH').mean(0))}** | **{f2(B('SF').mean(0))}** |")
print("\n".join(srows))
print("SH-refavg", pm(B("SH") - refavg), "| SF-refavg", pm(B("SF") - refavg), "| H-refavg", pm((B("H1") + B("H2")) / 2 - refavg), "| E-refavg", pm(np.array([E[s]["E"] for s in S2]) - refavg))
# per-seed spread of the four streams
sd = np.array([np.std(st[s], axis=0, ddof=1) for s in S2]).mean(0)
print("mean per-seed SD over 4 streams", sd.round(3))
print("each stream's ten-seed mean:", [f2(np.array([st[s][i] for s in S2]).mean(0)) for i in range(4)])
if ST:
    S3 = sorted(ST)
    ss = {s: [PS[s], ST[s]["R1"], ST[s]["R2"]] for s in S3}
    savg = np.array([np.mean(ss[s], axis=0) for s in S3])
    print("single seeds", S3, "start", f2(np.array([ST[s]["start"] for s in S3]).mean(0)))
    for s in S3:
        print(f"| {s} | {f2(ST[s]['start'])} | {f2(PS[s])} | {f2(ST[s]['R1'])} | {f2(ST[s]['R2'])} | {f2(np.mean(ss[s], axis=0))} |")
    print("single 3-stream mean", f2(savg.mean(0)), "each stream:", [f2(np.array([ss[s][i] for s in S3]).mean(0)) for i in range(3)])
    common = [s for s in S3 if s in S2]
    d = np.array([np.mean(st[s], axis=0) for s in common]) - np.array([np.mean(ss[s], axis=0) for s in common])
    print("dual(4) - single(3) on seeds", common, pm(d))
