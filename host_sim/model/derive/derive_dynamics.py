#!/usr/bin/python3
"""Independent symbolic derivation of D(q), C(q, qd), g(q) for the paper's 3-joint arm,
and a term-by-term comparison with the appendix as printed (OCR'd).

Run:  /usr/bin/python3 host_sim/model/derive/derive_dynamics.py
Needs Debian's python3-sympy. Output: for each appendix entry, "OK" or the residual
(appendix - derived), in the general case (products of inertia, z_i free) and in the
paper's case (products of inertia = 0, z_i = 0); then the derived entries of the paper's
case in the form coded in host_sim/model/src/robot.cpp. See docs/derivation.md.

Conventions (docs/design.md §2.2, §2.6): standard DH, A_i = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i),
link 1: d1 = 0.28 (symbol d1), a1 = 0, alpha1 = pi/2; link 2: a2; link 3: a3.
r_i = (x_i, y_i, z_i) is the centre of mass in frame i; I_i is the inertia tensor about
the centre of mass in frame-i axes, entries named as matrix entries:
I_i = [[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]]. Gravity along -z0, potential
P = sum_i m_i g z0-coordinate(c_i), g(q) = dP/dq. C by Christoffel symbols:
C_kj = sum_i 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k) qd_i.
"""
import sys
import sympy as sp

q = sp.symbols("q1:4", real=True)
dq = sp.symbols("dq1:4", real=True)
q1, q2, q3 = q
dq1, dq2, dq3 = dq
d1, a2, a3, g = sp.symbols("d1 a2 a3 g", positive=True)
m = sp.symbols("m1:4", positive=True)
x = sp.symbols("x1:4", real=True)
y = sp.symbols("y1:4", real=True)
z = sp.symbols("z1:4", real=True)
Ixx = sp.symbols("Ixx1:4"); Iyy = sp.symbols("Iyy1:4"); Izz = sp.symbols("Izz1:4")
Ixy = sp.symbols("Ixy1:4"); Ixz = sp.symbols("Ixz1:4"); Iyz = sp.symbols("Iyz1:4")


def dh(theta, d, a, alpha):
    ct, st, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([[ct, -st * ca, st * sa, a * ct],
                      [st, ct * ca, -ct * sa, a * st],
                      [0, sa, ca, d],
                      [0, 0, 0, 1]])


def derive():
    A = [dh(q1, d1, 0, sp.pi / 2), dh(q2, 0, a2, 0), dh(q3, 0, a3, 0)]
    T = [A[0], A[0] * A[1], A[0] * A[1] * A[2]]
    zaxes = [sp.Matrix([0, 0, 1])] + [T[i][:3, 2] for i in range(2)]
    D = sp.zeros(3, 3)
    P = 0
    for i in range(3):
        R = T[i][:3, :3]
        c = (T[i] * sp.Matrix([x[i], y[i], z[i], 1]))[:3, 0]
        Jv = c.jacobian(sp.Matrix(q))
        Jw = sp.zeros(3, 3)
        for j in range(i + 1):
            Jw[:, j] = zaxes[j]
        I = sp.Matrix([[Ixx[i], Ixy[i], Ixz[i]], [Ixy[i], Iyy[i], Iyz[i]], [Ixz[i], Iyz[i], Izz[i]]])
        D += m[i] * Jv.T * Jv + Jw.T * R * I * R.T * Jw
        P += m[i] * g * c[2]
    D = D.applyfunc(canon)
    G = sp.Matrix([canon(sp.diff(P, qi)) for qi in q])
    C = sp.zeros(3, 3)
    for k in range(3):
        for j in range(3):
            C[k, j] = canon(sum(sp.Rational(1, 2) * (sp.diff(D[k, j], q[i]) + sp.diff(D[k, i], q[j])
                                                     - sp.diff(D[i, j], q[k])) * dq[i] for i in range(3)))
    return D, C, G


def canon(e):
    """A canonical polynomial in sin/cos of q1, q2, q3 (no multiple angles, sin^2 -> 1 - cos^2),
    so that a zero difference prints as 0 and a non-zero one shows the offending terms."""
    e = sp.expand(sp.expand_trig(sp.expand(sp.nsimplify(e, rational=True))))
    for qi in q:
        e = sp.expand(e.subs(sp.sin(qi) ** 2, 1 - sp.cos(qi) ** 2))
        # higher powers
        for p in range(6, 2, -1):
            e = sp.expand(e.subs(sp.sin(qi) ** p, sp.sin(qi) ** (p - 2) * (1 - sp.cos(qi) ** 2)))
        e = sp.expand(e.subs(sp.sin(qi) ** 2, 1 - sp.cos(qi) ** 2))
    return e


# The appendix, transcribed as printed. OCR readings: "Ix_3", "Ix_2" inside the
# 2q-angle terms of C11/C12/C13/C21/C31 are read as Ixx (the matching D11 terms are Ixx);
# "cos(q_2) Ix_2" in the qd2 term of C12 is read as Ixz2 (from dD12/dq2).
APPENDIX = {
    "D11": """m3*a3*x3 - 0.5*Ixx2*cos(2*q2) + Ixy2*sin(2*q2) + 0.5*m3*a2**2*cos(2*q2) + 0.5*m3*x3**2*cos(2*q3+2*q2) + Iyy1 + 0.5*Iyy2*cos(2*q2)
 - m3*a3*y3*sin(2*q3+2*q2) + m3*a3*x3*cos(2*q3+2*q2) + 0.5*Ixx3 + 0.5*m3*a3**2*cos(2*q3+2*q2) + m3*a3*a2*cos(2*q2+q3)
 - m3*a2*y3*sin(2*q2+q3) - m3*x3*y3*sin(2*q3+2*q2) - m3*a2*y3*sin(q3) + m3*cos(q3)*a3*a2 + m3*a2*x3*cos(q3) + 0.5*m2*x2**2
 + m3*a2*x3*cos(2*q2+q3) + 0.5*Iyy3*cos(2*q3+2*q2) - 0.5*m3*y3**2*cos(2*q3+2*q2) - 0.5*Ixx3*cos(2*q3+2*q2) + 0.5*m2*y2**2 + 0.5*m3*y3**2
 + 0.5*Iyy2 + Ixy3*sin(2*q3+2*q2) + 0.5*Ixx2 + m2*z2**2 + m1*z1**2 + m1*x1**2 + m2*a2*x2 + 0.5*m3*a3**2 + m3*z3**2 + 0.5*Iyy3 + 0.5*m3*x3**2 + 0.5*m2*a2**2
 + 0.5*m3*a2**2 + 0.5*m2*x2**2*cos(2*q2) - 0.5*m2*y2**2*cos(2*q2) + 0.5*m2*a2**2*cos(2*q2) + m2*a2*x2*cos(2*q2) - m2*a2*y2*sin(2*q2) - m2*x2*y2*sin(2*q2)""",
    "D12": """Iyz3*cos(q3+q2) + Ixz3*sin(q3+q2) - m3*z3*a3*sin(q3+q2) - m3*z3*sin(q3+q2)*x3 + sin(q2)*Ixz2
 + cos(q2)*Iyz2 - m3*z3*cos(q3+q2)*y3 - m2*z2*cos(q2)*y2 - m2*z2*sin(q2)*x2 - m2*z2*sin(q2)*a2 - m3*z3*sin(q2)*a2""",
    "D13": "Iyz3*cos(q3+q2) + Ixz3*sin(q3+q2) - m3*z3*a3*sin(q3+q2) - m3*z3*sin(q3+q2)*x3 - m3*z3*cos(q3+q2)*y3",
    "D22": """Izz2 + 2*m3*a3*x3 + m2*x2**2 + m2*y2**2 + m3*y3**2 + Izz3 - 2*m3*a2*y3*sin(q3) + 2*m3*cos(q3)*a3*a2 + 2*m2*a2*x2
 + m3*a3**2 + m3*x3**2 + 2*m3*a2*x3*cos(q3) + m2*a2**2 + m3*a2**2""",
    "D23": "2*m3*a3*x3 + m3*y3**2 + Izz3 - m3*a2*y3*sin(q3) + m3*cos(q3)*a3*a2 + m3*a3**2 + m3*x3**2 + m3*a2*x3*cos(q3)",
    "D33": "2*m3*a3*x3 + m3*y3**2 + Izz3 + m3*a3**2 + m3*x3**2",
    "C11": """(-m2*a2*x2*sin(2*q2) - m2*a2*y2*cos(2*q2) - m2*x2*y2*cos(2*q2) - m3*a3*y3*cos(2*q3+2*q2)
 - m3*a2*x3*sin(2*q2+q3) - m3*x3*y3*cos(2*q2+2*q3) - m3*a3*x3*sin(2*q2+2*q3) - m3*a2*y3*cos(2*q2+q3)
 - m3*a3*a2*sin(2*q2+q3) + 0.5*Ixx3*sin(2*q2+2*q3) - 0.5*Iyy2*sin(2*q2) + Ixy2*cos(2*q2) + Ixy3*cos(2*q2+2*q3)
 - 0.5*m3*a3**2*sin(2*q2) + 0.5*m2*y2**2*sin(2*q2) - 0.5*m2*a2**2*sin(2*q2) - 0.5*m2*x2**2*sin(2*q2) - 0.5*m3*a3**2*sin(2*q3+2*q2)
 + 0.5*m3*y3**2*sin(2*q2+2*q3) - 0.5*m3*x3**2*sin(2*q3+2*q2) - 0.5*Iyy3*sin(2*q3+2*q2) + 0.5*Ixx2*sin(2*q2))*dq2
 + (-0.5*m3*a2*y3*cos(q3) - 0.5*m3*a2*x3*sin(q3) - m3*a3*y3*cos(2*q2+2*q3) - 0.5*m3*a2*x3*sin(2*q2+q3)
 - m3*x3*y3*cos(2*q2+2*q3) - m3*a3*x3*sin(2*q2+2*q3) - 0.5*m3*a2*y3*cos(2*q2+q3) - 0.5*m3*a3*a2*sin(2*q2+q3)
 - 0.5*m3*sin(q3)*a3*a2 + 0.5*Ixx3*sin(2*q2+2*q3) + Ixy3*cos(2*q2+2*q3) - 0.5*m3*a3**2*sin(2*q2+2*q3)
 + 0.5*m3*y3**2*sin(2*q2+2*q3) - 0.5*m3*x3**2*sin(2*q2+2*q3) - 0.5*Iyy3*sin(2*q2+2*q3))*dq3""",
    "C12": """(-m2*a2*x2*sin(2*q2) - m2*a2*y2*cos(2*q2) - m2*x2*y2*cos(2*q2) - m3*a3*y3*cos(2*q3+2*q2)
 - m3*a2*x3*sin(2*q2+q3) - m3*x3*y3*cos(2*q2+2*q3) - m3*a3*x3*sin(2*q2+2*q3) - m3*a2*y3*cos(2*q2+q3)
 - m3*a3*a2*sin(2*q2+q3) + 0.5*Ixx3*sin(2*q2+2*q3) - 0.5*Iyy2*sin(2*q2) + Ixy2*cos(2*q2) + Ixy3*cos(2*q2+2*q3)
 - 0.5*m3*a2**2*sin(2*q2) + 0.5*m2*y2**2*sin(2*q2) - 0.5*m2*a2**2*sin(2*q2) - 0.5*m2*x2**2*sin(2*q2) - 0.5*m3*a3**2*sin(2*q3+2*q2)
 + 0.5*m3*y3**2*sin(2*q2+2*q3) - 0.5*m3*x3**2*sin(2*q3+2*q2) - 0.5*Iyy3*sin(2*q3+2*q2) + 0.5*Ixx2*sin(2*q2))*dq1
 + (-m2*z2*cos(q2)*x2 - m3*z3*a3*cos(q3+q2) - m3*z3*cos(q3+q2)*x3 + m3*z3*sin(q3+q2)*y3 - Iyz3*sin(q3+q2)
 + Ixz3*cos(q3+q2) + m2*z2*sin(q2)*y2 - m3*z3*cos(q2)*a2 + cos(q2)*Ixz2 - sin(q2)*Iyz2 - m2*z2*cos(q2)*a2)*dq2
 + (-m3*z3*a3*cos(q3+q2) - m3*z3*cos(q3+q2)*x3 + m3*z3*sin(q3+q2)*y3 - Iyz3*sin(q3+q2) + Ixz3*cos(q3+q2))*dq3""",
    "C13": """(-0.5*m3*a2*y3*cos(q3) - 0.5*m3*a2*x3*sin(q3) - m3*a3*y3*cos(2*q3+2*q2) - 0.5*m3*a2*x3*sin(2*q2+q3)
 - m3*x3*y3*cos(2*q3+2*q2) - m3*a3*x3*sin(2*q3+2*q2) - 0.5*m3*a2*y3*cos(2*q2+q3) - 0.5*m3*a3*a2*sin(2*q2+q3)
 - 0.5*m3*sin(q3)*a3*a2 + 0.5*Ixx3*sin(2*q3+2*q2) + Ixy3*cos(2*q3+2*q2) - 0.5*m3*a3**2*sin(2*q3+2*q2)
 + 0.5*m3*y3**2*sin(2*q3+2*q2) - 0.5*m3*x3**2*sin(2*q3+2*q2) - 0.5*Iyy3*sin(2*q3+2*q2))*dq1
 + (-m3*z3*a3*cos(q3+q2) - m3*z3*cos(q3+q2)*x3 + m3*z3*sin(q3+q2)*y3 - Iyz3*sin(q3+q2) + Ixz3*cos(q3+q2))*dq2
 + (-m3*z3*a3*cos(q3+q2) - m3*z3*cos(q3+q2)*x3 + m3*z3*sin(q3+q2)*y3 - Iyz3*sin(q3+q2) + Ixz3*cos(q3+q2))*dq3""",
    "C21": """(m2*a2*x2*sin(2*q2) + m2*a2*y2*cos(2*q2) + m2*x2*y2*cos(2*q2) + m3*a3*y3*cos(2*q2+2*q3)
 + m3*a2*x3*sin(2*q2+q3) + m3*x3*y3*cos(2*q2+2*q3) + m3*a3*x3*sin(2*q2+2*q3) + m3*a2*y3*cos(2*q2+q3)
 + m3*a3*a2*sin(2*q2+q3) - 0.5*Ixx3*sin(2*q2+2*q3) + 0.5*Iyy2*sin(2*q2) - Ixy2*cos(2*q2) - Ixy3*cos(2*q2+2*q3)
 + 0.5*m3*a2**2*sin(2*q2) - 0.5*m2*y2**2*sin(2*q2) + 0.5*m2*a2**2*sin(2*q2) + 0.5*m2*x2**2*sin(2*q2) + 0.5*m3*a3**2*sin(2*q3+2*q2)
 - 0.5*m3*y3**2*sin(2*q3+2*q2) + 0.5*m3*x3**2*sin(2*q3+2*q2) + 0.5*Iyy3*sin(2*q3+2*q2) - 0.5*Ixx2*sin(2*q2))*dq1""",
    "C22": "(-m3*sin(q3)*a3*a2 - m3*a2*y3*cos(q3) - m3*a2*x3*sin(q3))*dq3",
    "C23": "(-m3*sin(q3)*a3*a2 - m3*a2*y3*cos(q3) - m3*a2*x3*sin(q3))*dq2 + (-m3*sin(q3)*a3*a2 - m3*a2*y3*cos(q3) - m3*a2*x3*sin(q3))*dq3",
    "C31": """(0.5*m3*a2*y3*cos(q3) + 0.5*m3*a2*x3*sin(q3) + m3*a3*y3*cos(2*q3+2*q2) + 0.5*m3*a2*x3*sin(2*q2+q3)
 + m3*x3*y3*cos(2*q3+2*q2) + m3*a3*x3*sin(2*q3+2*q2) + 0.5*m3*a2*y3*cos(2*q2+q3) + 0.5*m3*a3*a2*sin(2*q2+q3)
 + 0.5*m3*sin(q3)*a3*a2 - 0.5*Ixx3*sin(2*q3+2*q2) - Ixy3*cos(2*q3+2*q2) + 0.5*m3*a3**2*sin(2*q3+2*q2)
 - 0.5*m3*y3**2*sin(2*q3+2*q2) + 0.5*m3*x3**2*sin(2*q3+2*q2) + 0.5*Iyy3*sin(2*q3+2*q2))*dq1""",
    "C32": "(m3*sin(q3)*a3*a2 + m3*a2*y3*cos(q3) + m3*a2*x3*sin(q3))*dq2",
    "C33": "0",
    "G1": "0",
    "G2": "g*(m2*cos(q2)*a2 + m2*cos(q2)*x2 - m2*sin(q2)*y2 + m3*a3*cos(q3+q2) + m3*cos(q2)*a2 + m3*cos(q3+q2)*x3 - m3*sin(q3+q2)*y3)",
    "G3": "g*m3*(a3*cos(q3+q2) + cos(q3+q2)*x3 - sin(q3+q2)*y3)",
}


def paper_case(e):
    """Products of inertia and z_i are 0 (the paper's data, docs/design.md §2.6)."""
    subs = {s: 0 for s in list(Ixy) + list(Ixz) + list(Iyz) + list(z)}
    return sp.expand(e.subs(subs))


def main():
    D, C, G = derive()
    derived = {}
    for r in range(3):
        for c in range(3):
            derived[f"D{r+1}{c+1}"] = D[r, c]
            derived[f"C{r+1}{c+1}"] = C[r, c]
        derived[f"G{r+1}"] = G[r]
    ns = {str(s): s for s in (*q, *dq, d1, a2, a3, g, *m, *x, *y, *z, *Ixx, *Iyy, *Izz, *Ixy, *Ixz, *Iyz)}
    wrong = 0
    print("== appendix as printed minus derived (general case | paper case) ==")
    for key, text in APPENDIX.items():
        printed = canon(sp.sympify(text, locals=ns))
        res = canon(printed - derived[key])
        res_paper = paper_case(res)
        status_g = "OK" if res == 0 else "WRONG"
        status_p = "OK" if res_paper == 0 else "WRONG"
        print(f"{key}: general {status_g} | paper case {status_p}")
        if res != 0:
            print(f"   residual (general): {sp.factor_terms(res)}")
        if res_paper != 0:
            wrong += 1
            print(f"   residual (paper case): {sp.factor_terms(res_paper)}")
    # Symmetry partners the appendix only states by reference (D21 = D12 ...).
    for a, b in (("D21", "D12"), ("D31", "D13"), ("D32", "D23")):
        assert canon(derived[a] - derived[b]) == 0
    print("\n== derived, paper case (products of inertia = 0, z_i = 0) ==")
    s2, c2, s3, c3, s23, c23 = sp.symbols("s2 c2 s3 c3 s23 c23")
    for key in ("D11", "D12", "D13", "D22", "D23", "D33", "C11", "C12", "C13",
                "C21", "C22", "C23", "C31", "C32", "C33", "G1", "G2", "G3"):
        e = sp.trigsimp(sp.factor_terms(paper_case(derived[key])))
        print(f"{key} = {sp.collect(sp.expand(e), list(dq))}")
    return 0 if "--strict" not in sys.argv or wrong == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
