#!/usr/bin/env python3
"""Compare two reference tables row by row (same beta and criterion) at high precision.

usage: python3 compare_tables.py A.csv B.csv
Prints, per column, the maximum relative difference |a-b|/max(|a|,|b|) (absolute where both are 0),
and the row where it occurs.  Uses Python's decimal module (no mpmath needed).
"""
import csv
import sys
from decimal import Decimal, getcontext

getcontext().prec = 60
COLS = ['restitution', 'dissipated_fraction', 'duration', 'max_overlap', 'peak_force']


def load(p):
    with open(p) as f:
        return {(r['beta'], r['criterion']): r for r in csv.DictReader(f)}


def main():
    a, b = load(sys.argv[1]), load(sys.argv[2])
    keys = [k for k in a if k in b]
    print('rows compared: %d (only in first: %d, only in second: %d)'
          % (len(keys), len(set(a) - set(b)), len(set(b) - set(a))))
    worst_all = Decimal(0)
    for c in COLS:
        worst, where = Decimal(0), None
        for k in keys:
            x, y = Decimal(a[k][c]), Decimal(b[k][c])
            m = max(abs(x), abs(y))
            d = abs(x - y) / m if m > 0 else Decimal(0)
            if d > worst or where is None:
                worst, where = max(d, worst), (k if d >= worst else where)
        worst_all = max(worst_all, worst)
        print('%-20s max rel diff %.3e  at beta=%s %s' % (c, worst, where[0], where[1]))
    print('overall max rel diff %.3e' % worst_all)


if __name__ == '__main__':
    main()
