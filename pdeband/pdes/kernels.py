"""Compiled finite-volume kernels generated from the symbolic flux terms.

A segregation model is a list of :class:`FluxTerm`: species ``i`` receives the
face flux ``mobility * d(potential)/dz``. :func:`kernel_source` writes the
finite-volume kernel of such a list as Python source for numba: cell
quantities (the full composition, the mean friction and its Laplacian with
no-flux ghost cells), then for every interior face the face composition, the
face gradients, the mobilities (printed from their sympy expressions) and the
fluxes, which are added to one cell and taken from the other. Wall faces carry
no flux, so every species is conserved to round-off.

The same module holds the exact Jacobian of that kernel, ``jacobian``, in the
packed banded form of LAPACK (and of scipy's LSODA) for unknowns ordered cell by
cell: the mobilities are differentiated with sympy (:func:`mobility_partials`)
and the chain rule through the face composition, the face gradients, the
potentials and the tables is applied by the compiled helpers of
:mod:`pdeband.pdes.stencils`.

Kernels are written to a cache directory (``$PDEBAND_CACHE_DIR`` or
``~/.cache/pdeband``) under a name that hashes their source, and compiled with
``numba.njit(cache=True)``: a second process, or a second scene with the same
structure, loads the compiled kernel instead of compiling it again. Physical
parameters are arguments, not constants, so one kernel serves all scenes with
the same number of species and the same model.

.. autosummary::
   :nosignatures:

   FluxTerm
   kernel_source
   mobility_partials
   stencil_radius
   jacobian_bandwidth
   load_kernel
   cache_directory
"""

from __future__ import annotations

import functools
import hashlib
import importlib.util
import inspect
import os
import sys
from dataclasses import dataclass
from pathlib import Path

import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

# face symbols: composition c0..c{n-1} (normalised), gradients g0..g{n-2}
FACE_PARAMETERS = sp.symbols("K D_F kappa")
K, D_F, KAPPA = FACE_PARAMETERS
K_OF_C = sp.Function("K_of_C")
"""Composition-dependent segregation strength, tabulated on the face concentration."""
D_OF_G = sp.Function("D_of_g")
"""Gradient-dependent coefficient of the second-order model, tabulated on the gradient."""

POTENTIALS = ("mubar", "lap_mubar")
"""Named cell potentials besides the concentrations ``C0``, ``C1``, ...."""


def face_composition_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Symbols of the (normalised) face composition of all ``n`` species."""
    return sp.symbols(f"c0:{n}")


def face_gradient_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Symbols of the face gradients of the ``n - 1`` evolved concentrations."""
    return sp.symbols(f"g0:{n - 1}")


def friction_symbols(n: int) -> tuple[sp.Symbol, ...]:
    """Symbols of the species frictions."""
    return sp.symbols(f"mu0:{n}")


@dataclass(frozen=True)
class FluxTerm:
    """One term ``mobility * d(potential)/dz`` of the flux of species ``species``.

    Attributes:
        species: Index of the evolved concentration (0 .. n-2).
        mobility: Sympy expression in the face composition ``c_i``, face
            gradients ``g_i``, frictions ``mu_i`` and the parameters ``K``,
            ``D_F``, ``kappa`` (and the tables ``K_of_C``, ``D_of_g``).
        potential: ``"C<j>"`` (a concentration), ``"mubar"`` (the mean
            friction) or ``"lap_mubar"`` (its second derivative).
    """

    species: int
    mobility: sp.Expr
    potential: str


class _KernelPrinter(PythonCodePrinter):
    """Prints mobilities as numba-compatible Python, tables as lookups."""

    def _print_Function(self, expr):  # noqa: N802 - sympy's naming
        name = expr.func.__name__
        argument = self._print(expr.args[0])
        if name == "K_of_C":
            return f"_evaluate_table({argument}, table_nodes, table_coefficients)"
        if name == "D_of_g":
            return (
                f"_evaluate_table(math.asinh(abs({argument}) / table_scale), "
                "table_nodes, table_coefficients)"
            )
        return super()._print_Function(expr)

    def _print_Derivative(self, expr):  # noqa: N802 - sympy's naming
        """First derivatives of the tables, ``d K_of_C(c)/dc`` and ``d D_of_g(g)/dg``."""
        function = expr.expr
        variables = expr.variables
        name = getattr(function.func, "__name__", "")
        if (
            name not in ("K_of_C", "D_of_g") or len(variables) != 1
            or function.args[0] != variables[0]
        ):
            raise NotImplementedError(f"cannot print the derivative {expr}")
        argument = self._print(variables[0])
        if name == "K_of_C":
            return f"table_derivative({argument}, table_nodes, table_coefficients)"
        return (
            f"(table_derivative(math.asinh(abs({argument}) / table_scale), table_nodes, "
            f"table_coefficients) * asinh_slope({argument}, table_scale))"
        )


def _printer() -> _KernelPrinter:
    return _KernelPrinter({"fully_qualified_modules": False, "standard": "python3"})


def stencil_radius(terms: list[FluxTerm]) -> int:
    """Cells on either side of a face that its flux depends on.

    One for concentration and mean-friction potentials, two with ``lap_mubar``
    (its no-flux Laplacian reaches one cell further).

    Args:
        terms: The flux terms.

    Returns:
        int: 1 or 2.
    """
    return 2 if any(t.potential == "lap_mubar" for t in terms) else 1


def jacobian_bandwidth(n: int, terms: list[FluxTerm]) -> int:
    """Lower (= upper) bandwidth of the Jacobian for cell-major unknowns.

    The rate of a cell depends on the fields of ``radius`` cells on either side
    (:func:`stencil_radius`), each with ``n - 1`` fields: ``(radius + 1)(n - 1) - 1``.

    Args:
        n: Number of species.
        terms: The flux terms.

    Returns:
        int: The bandwidth.
    """
    return (stencil_radius(terms) + 1) * (n - 1) - 1


# ---------------------------------------------------------------------- code pieces
_MODULE_HEADER = [
    '"""Generated by pdeband.pdes.kernels: do not edit."""',
    "import math",
    "",
    "import numba as nb",
    "import numpy as np",
    "",
    "from pdeband.coefficient import _evaluate_table",
    "from pdeband.pdes.stencils import (",
    "    add_face_jacobian,",
    "    asinh_slope,",
    "    chain_face_derivatives,",
    "    face_composition,",
    "    face_composition_jacobian,",
    "    laplacian_gradient_weights,",
    "    table_derivative,",
    ")",
]


@functools.cache
def helper_fingerprint() -> str:
    """Hash of the compiled helpers that the generated kernels call.

    numba's on-disk cache of a kernel does not notice changes of the functions
    it calls (they are compiled into it), so the kernel source names this hash:
    a changed :mod:`pdeband.pdes.stencils` or table lookup gives new kernels.

    Returns:
        str: 16 hex digits.
    """
    from .. import coefficient
    from . import stencils

    text = inspect.getsource(stencils) + inspect.getsource(coefficient._evaluate_table.py_func)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def _needs_mubar(terms: list[FluxTerm]) -> bool:
    return any(t.potential in POTENTIALS for t in terms) or any(
        sp.Symbol("mubar") in t.mobility.free_symbols for t in terms
    )


def _prologue_lines(n: int) -> list[str]:
    """Parameters and frictions as local variables."""
    lines = [
        "    cells = c.shape[1]",
        "    K = par[0]",
        "    D_F = par[1]",
        "    kappa = par[2]",
        "    table_scale = par[3]",
    ]
    return lines + [f"    mu{i} = mu[{i}]" for i in range(n)]


def _cell_lines(n: int, terms: list[FluxTerm]) -> list[str]:
    """Cell quantities: full composition, mean friction, its no-flux Laplacian."""
    lines = [
        f"    full = np.empty(({n}, cells))",
        "    for j in range(cells):",
        "        rest = 1.0",
        f"        for i in range({n - 1}):",
        "            full[i, j] = c[i, j]",
        "            rest -= c[i, j]",
        f"        full[{n - 1}, j] = rest",
    ]
    if _needs_mubar(terms):
        lines += [
            "    mubar = np.zeros(cells)",
            "    for j in range(cells):",
            f"        for i in range({n}):",
            "            mubar[j] += full[i, j] * mu[i]",
        ]
    if any(t.potential == "lap_mubar" for t in terms):
        lines += [
            "    lap_mubar = np.empty(cells)",
            "    for j in range(cells):",
            "        left = mubar[j - 1] if j > 0 else mubar[j]",
            "        right = mubar[j + 1] if j < cells - 1 else mubar[j]",
            "        lap_mubar[j] = (left - 2.0 * mubar[j] + right) / (dz * dz)",
        ]
    return lines


def _face_variable_lines(n: int) -> list[str]:
    """Face composition ``c_i``, face gradients ``g_i`` and mean friction ``mubar_f``."""
    lines = [f"        c{i} = face[{i}]" for i in range(n)]
    lines += [f"        g{i} = (c[{i}, f] - c[{i}, f - 1]) / dz" for i in range(n - 1)]
    lines.append("        mubar_f = " + " + ".join(f"c{i} * mu{i}" for i in range(n)))
    return lines


def _face_mobility(term: FluxTerm) -> sp.Expr:
    """The mobility with the mean friction evaluated at the face (symbol ``mubar_f``)."""
    return term.mobility.subs(sp.Symbol("mubar"), sp.Symbol("mubar_f"))


def _gradient_code(potential: str) -> str:
    """Face gradient of a potential."""
    if potential.startswith("C"):
        return f"g{int(potential[1:])}"
    return f"(({potential}[f] - {potential}[f - 1]) / dz)"


def _rate_function(n: int, terms: list[FluxTerm], face_mobility: str) -> list[str]:
    """Source of ``evolution_rate``."""
    printer = _printer()
    lines = [
        "@nb.njit(cache=True)",
        "def evolution_rate(c, mu, par, table_nodes, table_coefficients, dz, out):",
        *_prologue_lines(n),
        *_cell_lines(n, terms),
        f"    face = np.empty({n})",
        "    for i in range(out.shape[0]):",
        "        for j in range(cells):",
        "            out[i, j] = 0.0",
        "    for f in range(1, cells):",
        f"        face_composition(full, f - 1, f, {face_mobility == 'harmonic'}, face)",
        *_face_variable_lines(n),
    ]
    for i in range(n - 1):
        parts = [
            f"({printer.doprint(_face_mobility(term))}) * {_gradient_code(term.potential)}"
            for term in terms if term.species == i
        ]
        flux = " + ".join(parts) if parts else "0.0"
        lines += [
            f"        flux = {flux}",
            f"        out[{i}, f - 1] += flux / dz",
            f"        out[{i}, f] -= flux / dz",
        ]
    return lines


def mobility_partials(n: int, term: FluxTerm) -> tuple[list[sp.Expr], list[sp.Expr]]:
    """Partial derivatives of a term's mobility at a face.

    The mean friction in a mobility is that of the face composition,
    ``mubar = sum_k c_k mu_k``, so ``dM/dc_k = dM/dc_k|_mubar + mu_k dM/dmubar``.
    Expressions are in terms of the symbol ``mubar_f`` (as printed in the kernel).

    Args:
        n: Number of species.
        term: The flux term.

    Returns:
        tuple: ``([dM/dc_k for k < n], [dM/dg_p for p < n - 1])``.
    """
    mobility = _face_mobility(term)
    mubar = sp.Symbol("mubar_f")
    mu = friction_symbols(n)
    by_mubar = sp.diff(mobility, mubar)
    by_composition = [
        sp.diff(mobility, ck) + mu[k] * by_mubar
        for k, ck in enumerate(face_composition_symbols(n))
    ]
    by_gradient = [sp.diff(mobility, gp) for gp in face_gradient_symbols(n)]
    return by_composition, by_gradient


def _potential_jacobian_lines(term: FluxTerm, n: int, radius: int) -> list[str]:
    """Derivative of ``mobility * gradient`` through the potential's gradient."""
    i = term.species
    left, right = radius - 1, radius
    if term.potential.startswith("C"):
        j = int(term.potential[1:])
        return [
            f"        local[{i}, {left}, {j}] -= mobility / dz",
            f"        local[{i}, {right}, {j}] += mobility / dz",
        ]
    if term.potential == "mubar":  # d mubar / d C_p = mu_p - mu_last in the same cell
        return [
            f"        for p in range({n - 1}):",
            f"            local[{i}, {left}, p] -= mobility * dmu[p] / dz",
            f"            local[{i}, {right}, p] += mobility * dmu[p] / dz",
        ]
    if term.potential == "lap_mubar":
        return [
            "        for s in range(4):",
            f"            for p in range({n - 1}):",
            f"                local[{i}, s, p] += mobility * lap_weights[s] * dmu[p]",
        ]
    raise ValueError(f"unknown potential {term.potential!r}")


def _species_jacobian_lines(
    n: int, i: int, terms: list[FluxTerm], radius: int, printer: _KernelPrinter
) -> list[str]:
    """Derivatives of the face flux of species ``i`` (all its terms)."""
    lines = ["        dflux_dc.fill(0.0)", "        dflux_dg.fill(0.0)"]
    for term in (t for t in terms if t.species == i):
        by_composition, by_gradient = mobility_partials(n, term)
        lines += [
            f"        mobility = {printer.doprint(_face_mobility(term))}",
            f"        gradient = {_gradient_code(term.potential)}",
        ]
        for k, expr in enumerate(by_composition):
            if expr != 0:
                lines.append(f"        dflux_dc[{k}] += ({printer.doprint(expr)}) * gradient")
        for p, expr in enumerate(by_gradient):
            if expr != 0:
                lines.append(f"        dflux_dg[{p}] += ({printer.doprint(expr)}) * gradient")
        lines += _potential_jacobian_lines(term, n, radius)
    lines.append(
        f"        chain_face_derivatives(dflux_dc, dflux_dg, d_left, d_right, dz, "
        f"{radius - 1}, {radius}, local[{i}])"
    )
    return lines


def _jacobian_function(n: int, terms: list[FluxTerm], face_mobility: str) -> list[str]:
    """Source of ``jacobian`` (packed banded, cell-major unknowns)."""
    printer = _printer()
    radius = stencil_radius(terms)
    lines = [
        "@nb.njit(cache=True)",
        "def jacobian(c, mu, par, table_nodes, table_coefficients, dz, band, out):",
        *_prologue_lines(n),
        *_cell_lines(n, terms),
        f"    dmu = np.empty({n - 1})",
        f"    for p in range({n - 1}):",
        f"        dmu[p] = mu[p] - mu[{n - 1}]",
        f"    face = np.empty({n})",
        f"    d_left = np.empty(({n}, {n - 1}))",
        f"    d_right = np.empty(({n}, {n - 1}))",
        f"    slopes = np.empty((2, {n}))",
        f"    dflux_dc = np.empty({n})",
        f"    dflux_dg = np.empty({n - 1})",
        f"    local = np.empty(({n - 1}, {2 * radius}, {n - 1}))",
        "    lap_weights = np.zeros(4)",
        "    out.fill(0.0)",
        "    for f in range(1, cells):",
        f"        face_composition_jacobian(full, f - 1, f, {face_mobility == 'harmonic'}, face, "
        "d_left, d_right, slopes)",
        *_face_variable_lines(n),
        "        local.fill(0.0)",
    ]
    if radius == 2:
        lines.append("        laplacian_gradient_weights(f, cells, dz, lap_weights)")
    for i in range(n - 1):
        if any(t.species == i for t in terms):
            lines += _species_jacobian_lines(n, i, terms, radius, printer)
    lines.append(f"        add_face_jacobian(local, f, {radius}, band, dz, out)")
    return lines


def kernel_source(n: int, terms: list[FluxTerm], face_mobility: str) -> str:
    """Python source of the finite-volume kernel and its Jacobian for ``n`` species.

    The module defines
    ``evolution_rate(c, mu, par, table_nodes, table_coefficients, dz, out)``
    with ``c`` and ``out`` of shape ``(n - 1, cells)``, ``mu`` the frictions
    and ``par = [K, D_F, kappa, table_scale]``, and
    ``jacobian(c, mu, par, table_nodes, table_coefficients, dz, band, out)``,
    the exact derivative of the rate with respect to the unknowns ordered cell
    by cell (``y[j (n - 1) + i] = C_i(j)``) in packed banded form,
    ``out[band + r - q, q] = d rate_r / d y_q``, ``out`` of shape
    ``(2 band + 1, cells (n - 1))`` with ``band >=``
    :func:`jacobian_bandwidth`. The Jacobian differentiates the mobilities
    symbolically and applies the chain rule through the face composition, the
    face gradients, the potentials (with the no-flux ghost cells) and the
    tables.

    Args:
        n: Number of species.
        terms: The flux terms.
        face_mobility: ``"harmonic"`` or ``"arithmetic"`` face composition.

    Returns:
        str: Module source.
    """
    lines = [
        *_MODULE_HEADER,
        f"# compiled helpers: {helper_fingerprint()}",
        "",
        "",
        *_rate_function(n, terms, face_mobility),
        "",
        "",
        *_jacobian_function(n, terms, face_mobility),
        "",
    ]
    return "\n".join(lines)


def cache_directory() -> Path:
    """Directory of the generated kernels (``$PDEBAND_CACHE_DIR`` or ``~/.cache/pdeband``).

    Returns:
        Path: The directory (created if needed).
    """
    root = os.environ.get("PDEBAND_CACHE_DIR")
    if root:
        path = Path(root)
    else:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
        path = Path(base) / "pdeband"
    path = path / "kernels"
    path.mkdir(parents=True, exist_ok=True)
    return path


_LOADED: dict[str, object] = {}


def load_kernel(source: str, name: str = "evolution_rate"):
    """Write (once) and import the kernel module of ``source``.

    Args:
        source: Module source from :func:`kernel_source`.
        name: Function of the module to return: ``"evolution_rate"`` or
            ``"jacobian"``.

    Returns:
        The module's function (a numba dispatcher).
    """
    digest = hashlib.sha256(source.encode()).hexdigest()[:16]
    module_name = f"pdeband_kernel_{digest}"
    module = _LOADED.get(module_name)
    if module is None:
        path = cache_directory() / f"{module_name}.py"
        if not path.exists() or path.read_text() != source:
            temporary = path.with_suffix(f".{os.getpid()}.tmp")
            temporary.write_text(source)
            os.replace(temporary, path)
        spec = importlib.util.spec_from_file_location(module_name, path)
        module = importlib.util.module_from_spec(spec)
        sys.modules[module_name] = module
        spec.loader.exec_module(module)
        _LOADED[module_name] = module
    return getattr(module, name)
