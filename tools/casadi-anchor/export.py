#!/usr/bin/env python3
"""Write CasADi's C code of the testbed's xdot, built from Fathom's own emitted expression DAG.

Usage: export.py GOLDEN_RS OUT_DIR

Reads `pub fn xdot` of the baked testbed as Fathom emits it (the golden file
codegen/tests/golden/testbed_auv_baked.rs, the same code the `generated` crate compiles): one
single-assignment `let` per operation. Each `let` becomes the same operation on CasADi SX
symbols (select(c, a, b) = a if c > 0 else b, as Fathom's shim). CasADi writes C functions
(OUT_DIR/cas_model.c and .h) of f (`cas_xdot`), of its Jacobians ∂f/∂x and ∂f/∂n by CasADi's
own differentiation (`cas_dfdx`, `cas_dfdn`, dense, column-major) and of all three from one
function (`cas_all`). CasADi applies its own simplifications, so its operations can differ
from Fathom's by rounding; the harness checks the agreement.
"""
import os
import re
import sys

import casadi as ca

golden, out_dir = sys.argv[1], sys.argv[2]
text = open(golden).read()
start = text.index("pub fn xdot(&self")
body = text[start:text.index("\n        }\n", start)]

x = ca.SX.sym("x", 6)
n = ca.SX.sym("n", 3)
env = {
    "x": x,
    "n": n,
    "sel": lambda c, a, b: ca.if_else(c > 0, a, b),
    "sqrt": ca.sqrt,
    "fabs": ca.fabs,
}
lets = 0
for line in body.splitlines():
    line = line.strip()
    m = re.match(r"let \((\w+), (\w+)\) = fathom_math::sin_cos\((\w+)\);$", line)
    if m:
        s, c, a = m.groups()
        env[s], env[c] = ca.sin(env[a]), ca.cos(env[a])
        lets += 1
        continue
    m = re.match(r"let (\w+) = (.*);$", line)
    if m:
        name, rhs = m.groups()
        for rust, py in [("select", "sel"), ("sqrt", "sqrt"), ("abs", "fabs")]:
            rhs = rhs.replace(f"fathom_math::{rust}(", f"{py}(")
        if "fathom_math::" in rhs:
            sys.exit(f"export.py: no translation for `{rhs}`")
        env[name] = eval(rhs, {"__builtins__": {}}, env)
        lets += 1
        continue
    if line.startswith("let "):
        sys.exit(f"export.py: cannot read `{line}`")

f = ca.vertcat(*[env[f"out{i}"] for i in range(6)])
# CasADi's own algorithmic differentiation of that f, dense (Fathom's outputs are dense arrays;
# CasADi's are column-major).
dfdx = ca.densify(ca.jacobian(f, x))
dfdn = ca.densify(ca.jacobian(f, n))
gen = ca.CodeGenerator("cas_model.c", {"with_header": True})
gen.add(ca.Function("cas_xdot", [x, n], [f]))
gen.add(ca.Function("cas_dfdx", [x, n], [dfdx]))
gen.add(ca.Function("cas_dfdn", [x, n], [dfdn]))
gen.add(ca.Function("cas_all", [x, n], [f, dfdx, dfdn]))
os.makedirs(out_dir, exist_ok=True)
cwd = os.getcwd()
os.chdir(out_dir)
gen.generate()
os.chdir(cwd)
print(
    f"export.py: {lets} lets of Fathom's xdot -> {out_dir}/cas_model.c: xdot, its Jacobians "
    f"by CasADi's AD, all three in one function (CasADi {ca.__version__})"
)
