"""Leave-one-out check of `lqri tune` on BorealTC: each run is held out, the others are tuned
(grouped by terrain), and the held-out run's r at its speed is predicted from its terrain's fit.

Usage: python3 scripts/tune_loo.py BOREALTC_FOLDER [LQRI_BINARY]
"""
import json, subprocess, math, os, sys
B = sys.argv[1]
L = sys.argv[2] if len(sys.argv) > 2 else 'target/release/lqri'
runs=[]
for t in sorted(os.listdir(B)):
    d=os.path.join(B,t)
    if not os.path.isdir(d): continue
    for f in sorted(os.listdir(d)):
        if f.startswith('imu_'):
            runs.append((t, f'{d}/{f},{d}/pro_{f[4:]}'))
def tune(rs):
    args=[L,'tune','--vehicle','husky','--target-speed-mps','0.5','--r0','0.01','--json']
    for t,r in rs: args+= [r,'--label',t]
    p=subprocess.run(args,capture_output=True,text=True)
    return json.loads(p.stdout) if p.returncode==0 else None
for i,(t,r) in enumerate(runs):
    own=tune([(t,r)])
    if own is None: print(t, r.split('/')[-1], 'no steady windows'); continue
    g=own['groups'][0]; lo,hi=g['fit']['speed_range_mps']; v=math.sqrt(lo*hi)
    meas=math.exp(g['fit']['ln_c']+g['fit']['slope']*math.log(v))
    others=[x for j,x in enumerate(runs) if j!=i]
    o=tune(others)
    if o is None: print('fail'); continue
    gg=[x for x in o['groups'] if x['label']==t]
    if not gg: print(t, r.split('/')[-1], 'no other run of this terrain'); continue
    pred=math.exp(gg[0]['fit']['ln_c']+gg[0]['fit']['slope']*math.log(v))
    print(f"{t:<11} {r.split('/')[-1][:6]} windows {g['windows']:4d} at {v:.2f} m/s: measured r {meas:.5f}, predicted {pred:.5f}, factor {pred/meas:.2f}")
