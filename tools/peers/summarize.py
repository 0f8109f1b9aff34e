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
modes = run['scene'].get('modes', {})
modes = 'all modes' if modes.get('sliding', True) and modes.get('rotation', True) else (
    'normal mode' if not modes.get('sliding', True) and not modes.get('rotation', True) else 'some modes')
rows[0] = ('softdyn (fast preset: %s, %s, %g t_M; %s)' % (run_scene['particle_scheme'], run_scene['contact_scheme'],
                                                       run_scene['dt_over_tm'], modes),) + rows[0][1:]

yade = os.path.join(out, 'yade-creep.json')
if os.path.exists(yade):
    y = json.load(open(yade))
    rows.append(('Yade 2023.02a, Law2_ScGeom_ImplicitLubricationPhys, res 2', y['N'], y['creep_steps'], y['creep_wall_s'],
                 y['creep_dt'] / t_st, y['creep_particle_steps_per_s'], y['creep_sim_time_s'] / t_st / y['creep_wall_s']))
elif os.path.exists(os.path.join(out, 'yade-creep.log')):
    print('Yade: no yade-creep.json (the creep stage failed, see yade-creep.log)', file=sys.stderr)

lmp = os.path.join(out, 'lammps.log')
txt = open(lmp).read() if os.path.exists(lmp) else ''
m = re.search(r'=== TIMED CREEP STAGE: N=(\d+) steps=(\d+) dt=(\S+)(?: pair=(\S+))? ===(.*?)=== END TIMED CREEP STAGE ===', txt, re.S)
if m:
    n, ls, dt = int(m.group(1)), int(m.group(2)), float(m.group(3))
    pairs = (m.group(4) or 'granular+lubricate').replace('granular', 'granular (Hertz)').replace('+', ' + ')
    version = re.search(r'^LAMMPS \((.*?)\)', txt, re.M)
    loop = float(re.search(r'Loop time of (\S+) on', m.group(5)).group(1))
    rows.append(('LAMMPS %s, %s' % (version.group(1) if version else '?', pairs), n, ls, loop, dt / t_st, n * ls / loop, ls * dt / t_st / loop))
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
