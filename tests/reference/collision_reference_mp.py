#!/usr/bin/env python3
"""Independent cross-check of collision_reference_gen.cpp in arbitrary precision (mpmath).

Same physics, separately written code and different arithmetic: the Sundman-regularised system
    u' = v/2,  v' = -(5/4) u^4 - beta u^2 v,  s' = u,  w' = 2 beta u^2 v^2   (' = d/dsigma)
u(0)=0, v(0)=1, integrated by a Taylor-series method of order ORDER at mp.dps digits; events are
located on the step polynomial with mpmath.findroot (Illinois, bracketed).
Prints the same CSV columns as the C++ generator.

usage: python3 collision_reference_mp.py [dps] [order] [tol] [beta ...]  > table_mp.csv
"""
import sys
import mpmath as mp


def taylor(beta, u0, v0, s0, w0, P):
    u = [u0]; v = [v0]; s = [s0]; w = [w0]; a = []; b = []; c = []; d = []
    for k in range(P):
        ak = mp.fdot(u[:k + 1], u[k::-1]); a.append(ak)
        bk = mp.fdot(a[:k + 1], a[k::-1]); b.append(bk)
        ck = mp.fdot(a[:k + 1], v[k::-1]); c.append(ck)
        dk = mp.fdot(c[:k + 1], v[k::-1]); d.append(dk)
        u.append(v[k] / (2 * (k + 1)))
        v.append((-mp.mpf(5) / 4 * bk - beta * ck) / (k + 1))
        s.append(u[k] / (k + 1))
        w.append(2 * beta * dk / (k + 1))
    return u, v, s, w


def ev(cf, t):
    return mp.polyval(cf[::-1], t)


def solve(beta, P, tol):
    beta = mp.mpf(beta)
    u0, v0, s0, w0 = mp.mpf(0), mp.mpf(1), mp.mpf(0), mp.mpf(0)
    h = mp.mpf('0.1')
    xmax = None; fmax = None; force = None; overlap = None
    nsub = 8
    steps = 0
    while overlap is None:
        steps += 1
        U, V, S, W = taylor(beta, u0, v0, s0, w0, P)
        # step size: last two terms below tol * (size of the component over the last step)
        # radius estimate from the last six coefficients (the elastic series at sigma = 0 have
        # gaps of 5), then the order-P term is <= tol * (size of the component over the last step)
        # (iterated, because the scales depend on the step: a poor first guess cannot inflate them)
        for _ in range(4):
            rho = mp.inf
            for cf in (U, V):
                sc = max(abs(cf[k]) * h ** k for k in range(P + 1))
                for k in range(P - 5, P + 1):
                    if cf[k] != 0 and sc > 0:
                        rho = min(rho, (sc / abs(cf[k])) ** (mp.mpf(1) / k))
            h = rho * tol ** (mp.mpf(1) / P) if rho < mp.inf else 2 * h

        def st(t):
            return ev(U, t), ev(V, t), ev(S, t), ev(W, t)

        def G(t):
            uu, vv = ev(U, t), ev(V, t)
            return mp.mpf(5) / 4 * uu ** 2 + beta * vv

        def dF(t):
            uu, vv = ev(U, t), ev(V, t)
            up = vv / 2
            vp = -mp.mpf(5) / 4 * uu ** 4 - beta * uu ** 2 * vv
            return up * (mp.mpf(5) / 4 * uu ** 2 + beta * vv) + uu * (mp.mpf(5) / 2 * uu * up + beta * vp)

        def root(f, t0, t1):
            return mp.findroot(f, (t0, t1), solver='illinois', tol=mp.mpf(10) ** (-2 * mp.mp.dps))

        t0 = mp.mpf(0)
        for j in range(1, nsub + 1):
            t1 = h * j / nsub
            end_here = False
            if ev(U, t0) > 0 and ev(U, t1) <= 0:
                t1 = root(lambda t: ev(U, t), t0, t1)
                end_here = True
            if xmax is None and ev(V, t0) > 0 and ev(V, t1) <= 0:
                xmax = ev(U, root(lambda t: ev(V, t), t0, t1)) ** 2
            if dF(t0) > 0 and dF(t1) <= 0:
                tr = root(dF, t0, t1)
                uu, vv = ev(U, tr), ev(V, tr)
                f = uu * (mp.mpf(5) / 4 * uu ** 2 + beta * vv)
                fmax = f if fmax is None else max(fmax, f)
            if beta > 0 and force is None and G(t0) > 0 and G(t1) <= 0:
                uu, vv, ss, ww = st(root(G, t0, t1))
                force = (-vv, ww + uu ** 5, ss)
            if end_here:
                uu, vv, ss, ww = st(t1)
                overlap = (-vv, ww, ss)
                break
            t0 = t1
        u0, v0, s0, w0 = st(h)
        if steps > 10 ** 7:
            raise RuntimeError('step limit')
    if force is None:
        force = overlap  # beta = 0: the force end is the overlap end
    return overlap, force, xmax, fmax, steps


def main():
    dps = int(sys.argv[1]) if len(sys.argv) > 1 else 45
    P = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    mp.mp.dps = dps
    tol = mp.mpf(sys.argv[3]) if len(sys.argv) > 3 else mp.mpf(10) ** (-(dps - 3))
    betas = sys.argv[4:] or ['0', '1e-12', '1e-10', '1e-8', '1e-6', '1e-5', '1e-4', '1e-3', '3e-3',
                             '0.01', '0.03', '0.1', '0.3', '0.5', '1', '2', '3', '5', '10', '20', '30',
                             '100', '1000']
    print('beta,criterion,restitution,dissipated_fraction,duration,max_overlap,peak_force')
    for b in betas:
        ov, fo, xm, fm, n = solve(b, P, tol)
        for name, r in (('overlap', ov), ('force', fo)):
            print(','.join([b, name] + [mp.nstr(q, dps - 5, min_fixed=1, max_fixed=0) for q in (r[0], r[1], r[2], xm, fm)]))
        sys.stdout.flush()
        print('beta=%s steps=%d' % (b, n), file=sys.stderr)


if __name__ == '__main__':
    main()
