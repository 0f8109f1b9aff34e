# The strain curves of creep runs against a reference run: python3 compare.py REF RUN...
# (the largest deviation of gamma(t), the relative deviation at t = 10, 25, 50, 100 t_St, the
# CPU seconds of RUN.time, steps, rejected steps, Delta of softdyn analyze).
import csv, json, sys, bisect, os
def load(d):
    r=list(csv.DictReader(open(f'{d}/series.csv')))
    return [float(x['t']) for x in r],[float(x['gamma']) for x in r]
def interp(t,g,x):
    i=bisect.bisect_left(t,x)
    if i<=0: return g[0]
    if i>=len(t): return g[-1]
    f=(x-t[i-1])/(t[i]-t[i-1]); return g[i-1]+f*(g[i]-g[i-1])
ref=sys.argv[1]
tr,gr=load(ref)
for d in sys.argv[2:]:
    if not os.path.exists(f'{d}/final.json'): print(d,'not finished'); continue
    t,g=load(d)
    dev=max(abs(gi-interp(tr,gr,ti)) for ti,gi in zip(t,g) if ti<=tr[-1])
    at={}
    for T in (10,25,50,100):
        at[T]=interp(t,g,T)/interp(tr,gr,T)-1
    r=json.load(open(f'{d}/run.json'))
    cpu=open(f'{d}.time').read().split()[0] if os.path.exists(f'{d}.time') else '?'
    os.system(f"{os.environ.get('SOFTDYN', 'target/release/softdyn')} analyze {d} > /dev/null 2>&1")
    a=json.load(open(f'{d}/analysis.json'))
    sc=r.get('step_control') or {}
    print(f"{d:12s} cpu {cpu:>7s} steps {r['steps']:6d} rej {sc.get('rejected','-')!s:>5} maxdev {dev:.2e} rel gamma@10,25,50,100: " + " ".join(f"{at[T]:+.2e}" for T in at) + f" Delta {a.get('delta')}")
