#!/usr/bin/python3
"""Loss events and re-acquisitions per loss event from log.csv (batch folders or run folders).

The same definitions as metrics.json's loss_events, max_reacquisitions_per_loss_event and
reacquisitions (src/sim/metrics.hpp), for outputs whose metrics.json predates them: a loss
event is the servoing steps without a measurement (s1 not finite) after the first one with a
measurement, where losses less than GAP_S = 1 s of uninterrupted measurement apart are one
event; a re-acquisition is a return of the measurement that stays CONFIRM_S = 0.3 s (or to the
end of the run). CONFIRM_S=0 in the environment counts every return (the flicker at the border).

Usage: scripts/loss_events.py DIR...   (prints per folder: runs, loss events, re-acquisitions,
the distribution of re-acquisitions per event and the runs with the most)
"""
import csv, math, os, sys, collections

GAP_S = 1.0

CONFIRM_S = float(os.environ.get("CONFIRM_S", "0.3"))

def events_of(log):
    """[(start_t, re-acquisitions)] per loss event, as metrics.json (src/sim/metrics.hpp)."""
    with open(log) as f:
        r = csv.reader(f)
        h = next(r)
        it, ic, i1 = h.index('t'), h.index('controller'), h.index('s1')
        seen = False; prev_valid = False; ev = None; events = []; since = 0.0; pending = False
        for row in r:
            if row[ic] in ('landing', 'landed'):
                continue
            t = float(row[it])
            try:
                valid = math.isfinite(float(row[i1]))
            except ValueError:
                valid = False
            if valid:
                if not seen or not prev_valid:
                    since = t
                pending = pending or (seen and not prev_valid)
                seen = True
                if pending and t - since >= CONFIRM_S - 1e-9:
                    if ev is not None:
                        ev[1] += 1
                    pending = False
                if ev is not None and t - since >= GAP_S - 1e-9:
                    events.append(ev); ev = None
            elif seen:
                pending = False
                if ev is None:
                    ev = [t, 0]
            prev_valid = valid
        if ev is not None:
            if pending:
                ev[1] += 1
            events.append(ev)
    return events

def main(dirs):
    for d in dirs:
        runs = sorted(os.listdir(os.path.join(d, 'runs'))) if os.path.isdir(os.path.join(d, 'runs')) else [None]
        dist = collections.Counter(); worst = []; nev = 0; nre = 0; nruns = 0
        for run in runs:
            rd = os.path.join(d, 'runs', run) if run else d
            log = os.path.join(rd, 'log.csv')
            if not os.path.exists(log):
                continue
            nruns += 1
            evs = events_of(log)
            for t0, k in evs:
                dist[k] += 1; nev += 1; nre += k
                worst.append((k, run or d, t0))
        worst.sort(key=lambda w: -w[0])
        print(f'{d}: {nruns} runs, {nev} loss events, {nre} re-acquisitions; per event: ' +
              ', '.join(f'{k}: {dist[k]}' for k in sorted(dist)))
        print('  most: ' + ', '.join(f'{r} {k} (t={t:.2f})' for k, r, t in worst[:8]))

if __name__ == '__main__':
    main(sys.argv[1:])
