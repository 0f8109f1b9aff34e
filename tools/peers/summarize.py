#!/usr/bin/env python3
"""The side-by-side table of tools/peers/run.sh: particle-steps per second and simulated t_St
per wall second of each code's timed creep stage, and their ratios to softdyn's."""
import json
import os
import re
import sys

out = sys.argv[1] if len(sys.argv) > 1 else 'target/peers'
p = json.load(open(os.path.join(out, 'params.json')))
t_st = p['t_st']
rows = []

run = json.load(open(os.path.join(out, 'softdyn-run', 'run.json')))
steps, wall = run['steps'], run['wall_seconds']
t = run['time']  # t_St (reduced units)
rows.append(('softdyn (fast preset)', 1000, steps, wall, t / steps, 1000 * steps / wall, t / wall))

run_scene = run['scene']['numerics']
rows[0] = ('softdyn (fast preset: %s, %s, %g t_M)' % (run_scene['particle_scheme'], run_scene['contact_scheme'],
                                                   run_scene['dt_over_tm']),) + rows[0][1:]

yade = os.path.join(out, 'yade-creep.json')
if os.path.exists(yade):
    y = json.load(open(yade))
    rows.append(('Yade 2023.02a, Law2_ScGeom_ImplicitLubricationPhys, res 2', y['N'], y['creep_steps'], y['creep_wall_s'],
                 y['creep_dt'] / t_st, y['creep_particle_steps_per_s'], y['creep_sim_time_s'] / t_st / y['creep_wall_s']))
else:
    print('Yade: no yade-creep.json (the creep stage failed, see yade-creep.log)', file=sys.stderr)

lmp = os.path.join(out, 'lammps.log')
txt = open(lmp).read() if os.path.exists(lmp) else ''
m = re.search(r'=== TIMED CREEP STAGE: N=(\d+) steps=(\d+) dt=(\S+) ===(.*?)=== END TIMED CREEP STAGE ===', txt, re.S)
if m:
    n, ls, dt = int(m.group(1)), int(m.group(2)), float(m.group(3))
    loop = float(re.search(r'Loop time of (\S+) on', m.group(4)).group(1))
    rows.append(('LAMMPS 29Sep2021, granular (Hertz) + lubricate', n, ls, loop, dt / t_st, n * ls / loop, ls * dt / t_st / loop))
else:
    err = re.search(r'^ERROR.*$', txt, re.M)
    print('LAMMPS: timed stage not found in lammps.log' + (' (%s)' % err.group(0) if err else ''), file=sys.stderr)

load = open(os.path.join(out, 'load.txt')).read().split('\n')
print('load averages (before, after the timed stages):', ' | '.join(l.split('load average:')[-1].strip() for l in load if l))
print()
print('| code | N | steps | wall s | dt / t_St | particle-steps/s | ratio | t_St per wall s | ratio |')
print('|---|---|---|---|---|---|---|---|---|')
ps0, ts0 = rows[0][5], rows[0][6]
for name, n, s, w, dt, ps, ts in rows:
    print('| %s | %d | %d | %.1f | %.2e | %.3g | %.2f | %.3g | %.3f |' % (name, n, s, w, dt, ps, ps / ps0, ts, ts / ts0))
