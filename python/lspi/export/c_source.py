"""The greedy policy of an agent as one C99 source file and one header, no heap, no Eigen.

The generated ``NAME.c`` holds the agent's basis (dictionary points or RBF centres), the kernel's
1 / (2 sigma), theta by action term and the action space as ``static const`` arrays, and computes
the greedy action (1) as the library does: the kernel vector (34), the coefficients of Q(s, .) in
the action basis, and the exact argmax of the Chebyshev polynomial (7) (the same candidates and tie
rule as ``lspi::chebyshev_argmax``: the interval's ends and the real roots of the derivative,
isolated by recursion on the degree and bisection) or the first best discrete action. OKLSPI takes
the best of Q([s; u]) over its action set. It links with ``-lm`` only; the only library call is
``exp``. Results agree with ``agent.greedy`` to rounding (tested).

``exp="inline"`` replaces the C library's exp by one written into the source (:data:`_INLINE_EXP`):
branch-free, so that a compiler vectorises the kernel loop over the entries with it (``-O3``), where
a call of the C library's exp per entry cannot be (about 4.5 ns each here: 121 calls alone exceed
0.3 us). It is accurate to a few units in the last place, so the greedy action differs from the
library's by rounding only (bench/export.py reports the largest difference; tested to 1e-9).

``exp="libmvec"`` keeps the C library's exp but calls its vector form, glibc's libmvec (x86-64:
``_ZGVeN8v_exp``, ``_ZGVdN4v_exp`` or ``_ZGVbN2v_exp``, the widest the compiler's target flags
allow; ``-lm`` links it), several entries per call, and the scalar exp for the remainder and on other
C libraries. No other flag is needed (in particular not ``-ffast-math``, which would also license
reassociation elsewhere).

    double NAME_greedy(const double state[NAME_STATE_DIM]);
"""

from __future__ import annotations

import os
import re
from typing import Any, List, Tuple, Union

import numpy as np

from .. import _core
from .._atomic import replaced

__all__ = ["export_c"]

PathLike = Union[str, "os.PathLike[str]"]

# The exact argmax of a Chebyshev series on [-1, 1]: a C99 port of lspi::chebyshev_argmax
# (cpp/src/chebyshev.cpp), with the same closed form for degree 2.
_CHEBYSHEV_ARGMAX = r"""
#define LSPI_MAX_TERMS 13

static double lspi_series(const double* c, int terms, double x) {
  double b1 = 0.0, b2 = 0.0;
  int k;
  for (k = terms - 1; k >= 1; --k) {
    const double b0 = c[k] + 2.0 * x * b1 - b2;
    b2 = b1;
    b1 = b0;
  }
  return terms == 0 ? 0.0 : c[0] + x * b1 - b2;
}

static double lspi_horner(const double* p, int degree, double x) {
  double value = p[degree];
  int k;
  for (k = degree - 1; k >= 0; --k) value = value * x + p[k];
  return value;
}

static double lspi_bisect(const double* p, int degree, double lo, double hi, double p_lo) {
  int it;
  for (it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    double p_mid;
    if (mid <= lo || mid >= hi) break;
    p_mid = lspi_horner(p, degree, mid);
    if (p_mid == 0.0) return mid;
    if ((p_mid < 0.0) == (p_lo < 0.0)) {
      lo = mid;
      p_lo = p_mid;
    } else {
      hi = mid;
    }
  }
  return 0.5 * (lo + hi);
}

static int lspi_interior_roots(const double* p, int degree, double* roots) {
  double derivative[LSPI_MAX_TERMS] = {0.0};
  double critical[LSPI_MAX_TERMS] = {0.0};
  int n_critical, count = 0, i, k;
  double lo = -1.0, p_lo;
  while (degree > 0 && p[degree] == 0.0) --degree;
  if (degree <= 0) return 0;
  if (degree == 1) {
    const double r = -p[0] / p[1];
    if (r > -1.0 && r < 1.0) {
      roots[0] = r;
      return 1;
    }
    return 0;
  }
  for (k = 1; k <= degree; ++k) derivative[k - 1] = k * p[k];
  n_critical = lspi_interior_roots(derivative, degree - 1, critical);
  p_lo = lspi_horner(p, degree, lo);
  for (i = 0; i <= n_critical; ++i) {
    const double hi = i < n_critical ? critical[i] : 1.0;
    const double p_hi = lspi_horner(p, degree, hi);
    if (p_lo == 0.0 && lo > -1.0) {
      if (count == 0 || roots[count - 1] != lo) roots[count++] = lo;
    } else if (p_hi != 0.0 && (p_lo < 0.0) != (p_hi < 0.0)) {
      roots[count++] = lspi_bisect(p, degree, lo, hi, p_lo);
    }
    lo = hi;
    p_lo = p_hi;
  }
  return count;
}

static double lspi_chebyshev_argmax(const double* c, int terms) {
  const int m = terms - 1;
  double power[LSPI_MAX_TERMS] = {0.0}, t_prev[LSPI_MAX_TERMS] = {0.0}, t_curr[LSPI_MAX_TERMS] = {0.0};
  double t_next[LSPI_MAX_TERMS], derivative[LSPI_MAX_TERMS] = {0.0}, roots[LSPI_MAX_TERMS] = {0.0};
  double best = -1.0, best_value;
  int constant = 1, j, k, n_roots, i;
  for (j = 1; j <= m; ++j) constant = constant && c[j] == 0.0;
  if (m < 1 || constant) return 0.0;
  best_value = lspi_series(c, terms, -1.0);
  if (m == 2) {
    if (c[2] != 0.0) {
      const double critical = -c[1] / (4.0 * c[2]);
      if (critical > -1.0 && critical < 1.0) {
        const double value = lspi_series(c, terms, critical);
        if (value > best_value) {
          best_value = value;
          best = critical;
        }
      }
    }
    if (lspi_series(c, terms, 1.0) > best_value) best = 1.0;
    return best;
  }
  t_prev[0] = 1.0;
  t_curr[1] = 1.0;
  power[0] += c[0];
  for (k = 0; k <= 1; ++k) power[k] += c[1] * t_curr[k];
  for (j = 2; j <= m; ++j) {
    for (k = 0; k < LSPI_MAX_TERMS; ++k) t_next[k] = 0.0;
    for (k = 0; k < j; ++k) t_next[k + 1] += 2.0 * t_curr[k];
    for (k = 0; k <= j - 2; ++k) t_next[k] -= t_prev[k];
    for (k = 0; k <= j; ++k) power[k] += c[j] * t_next[k];
    for (k = 0; k < LSPI_MAX_TERMS; ++k) {
      t_prev[k] = t_curr[k];
      t_curr[k] = t_next[k];
    }
  }
  for (k = 1; k <= m; ++k) derivative[k - 1] = k * power[k];
  n_roots = lspi_interior_roots(derivative, m - 1, roots);
  for (i = 0; i < n_roots; ++i) {
    const double value = lspi_series(c, terms, roots[i]);
    if (value > best_value) {
      best_value = value;
      best = roots[i];
    }
  }
  if (lspi_series(c, terms, 1.0) > best_value) best = 1.0;
  return best;
}
"""


def _array(values: np.ndarray) -> str:
    """A C initialiser that round-trips every double exactly (17 significant digits)."""
    flat = np.asarray(values, dtype=np.float64)
    if flat.ndim == 1:
        return "{" + ", ".join(repr(float(x)) for x in flat) + "}"
    return "{\n  " + ",\n  ".join(_array(row) for row in flat) + "\n}"


# Names of C99 and POSIX headers: a NAME.h of one of these would shadow it on the include path.
_HEADERS = {"assert", "complex", "ctype", "errno", "fenv", "float", "inttypes", "iso646", "limits", "locale",
            "math", "setjmp", "signal", "stdarg", "stdbool", "stddef", "stdint", "stdio", "stdlib", "string",
            "tgmath", "time", "wchar", "wctype", "unistd", "fcntl", "pthread"}


def _check_name(name: Any, limit: int = 63) -> None:
    """A C identifier of at most ``limit`` characters that is not reserved (no leading underscore:
    C reserves those for the implementation) and names no standard header."""
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", name) or len(name) > limit:
        raise ValueError(f"name: expected a C identifier of at most {limit} characters starting with a letter, "
                         f"got {name!r}")
    if name.lower() in _HEADERS:
        raise ValueError(f"name: {name!r} would shadow the C header <{name.lower()}.h>; choose another")


# exp(x) for x <= 0, for the kernel exp(-q) (34): 2^n exp(r) with n = round(x / ln 2) and
# r = x - n ln 2 (ln 2 in two parts, Cody and Waite), exp(r) by its Taylor series to degree 13 on
# |r| <= ln(2) / 2 (truncation below 1e-17 relative). n is read from the bits of x / ln 2 + 1.5 2^52
# and 2^n built in the exponent field, without an int conversion or a branch; x < -708 gives 0, as
# the library flushes kernel values below exp(-708). All of it vectorises; the Horner steps are fused
# multiply-adds where the target has them (one rounding fewer each). The constants are written in
# hexadecimal (exact), and where C evaluates in a wider format (FLT_EVAL_METHOD != 0, x87) the
# rounding tricks do not hold: the C library's exp is used there instead.
_INLINE_EXP = r"""
/* p * r + c, fused where the target has a fast fma (C99's FP_FAST_FMA), else two operations. */
#ifdef FP_FAST_FMA
#define LSPI_MADD(p, r, c) fma(p, r, c)
#else
#define LSPI_MADD(p, r, c) ((p) * (r) + (c))
#endif
static double lspi_exp_nonpositive(double x) {
#if defined(FLT_EVAL_METHOD) && FLT_EVAL_METHOD != 0
  /* Wider intermediates (x87): the rounding tricks below need double arithmetic; the C library's
     exp instead, flushed below exp(-708) as the library does. */
  return x < -708.0 ? 0.0 : exp(x);
#else
  const double shifter = 0x1.8p52; /* 1.5 * 2^52: adding it rounds to an integer */
  const double t = x * 0x1.71547652b82fep0 + shifter; /* x / ln 2 + shifter */
  const double n = t - shifter;
  const double r = (x - n * 0x1.62e42feep-1) - n * 0x1.a39ef35793c76p-33; /* ln 2 in two parts */
  uint64_t bits, scale_bits;
  double scale, p;
  memcpy(&bits, &t, sizeof bits);
  scale_bits = (bits << 52) + ((uint64_t)1023 << 52);
  memcpy(&scale, &scale_bits, sizeof scale);
  p = 1.0 / 6227020800.0;
  p = LSPI_MADD(p, r, 1.0 / 479001600.0);
  p = LSPI_MADD(p, r, 1.0 / 39916800.0);
  p = LSPI_MADD(p, r, 1.0 / 3628800.0);
  p = LSPI_MADD(p, r, 1.0 / 362880.0);
  p = LSPI_MADD(p, r, 1.0 / 40320.0);
  p = LSPI_MADD(p, r, 1.0 / 5040.0);
  p = LSPI_MADD(p, r, 1.0 / 720.0);
  p = LSPI_MADD(p, r, 1.0 / 120.0);
  p = LSPI_MADD(p, r, 1.0 / 24.0);
  p = LSPI_MADD(p, r, 1.0 / 6.0);
  p = LSPI_MADD(p, r, 0.5);
  p = LSPI_MADD(p, r, 1.0);
  p = LSPI_MADD(p, r, 1.0);
  return x < -708.0 ? 0.0 : p * scale;
#endif
}
"""
# The C library's own vector exp: glibc's libmvec (x86-64; ``-lm`` links it, as libm.so names it), called
# through its documented vector ABI, the widest the compilation allows (AVX-512: 8 lanes, AVX2: 4,
# SSE2: 2). glibc documents it within 4 ulp of exp (the scalar exp is within 1). Elsewhere (another C
# library, another architecture) the scalar exp is used, with the same results to rounding.
_LIBMVEC_EXP = r"""
#if defined(__GLIBC__) && defined(__x86_64__) && defined(__AVX512F__)
#include <immintrin.h>
__m512d _ZGVeN8v_exp(__m512d x); /* glibc's libmvec */
#define LSPI_LANES 8
#define LSPI_VEXP(k) _mm512_storeu_pd(k, _ZGVeN8v_exp(_mm512_sub_pd(_mm512_setzero_pd(), _mm512_loadu_pd(k))))
#elif defined(__GLIBC__) && defined(__x86_64__) && defined(__AVX2__)
#include <immintrin.h>
__m256d _ZGVdN4v_exp(__m256d x); /* glibc's libmvec */
#define LSPI_LANES 4
#define LSPI_VEXP(k) _mm256_storeu_pd(k, _ZGVdN4v_exp(_mm256_sub_pd(_mm256_setzero_pd(), _mm256_loadu_pd(k))))
#elif defined(__GLIBC__) && defined(__x86_64__)
#include <emmintrin.h>
__m128d _ZGVbN2v_exp(__m128d x); /* glibc's libmvec */
#define LSPI_LANES 2
#define LSPI_VEXP(k) _mm_storeu_pd(k, _ZGVbN2v_exp(_mm_sub_pd(_mm_setzero_pd(), _mm_loadu_pd(k))))
#else
#define LSPI_LANES 1
#define LSPI_VEXP(k) (*(k) = exp(-*(k)))
#endif
"""
EXP_KINDS = ("libm", "inline", "libmvec")


def export_c(agent: Any, directory: PathLike, name: str = "lspi_policy", exp: str = "libm") -> Tuple[str, str]:
    """Write ``NAME.h`` and ``NAME.c`` with the greedy policy of ``agent`` into ``directory``.

    Parameters
    ----------
    agent : lspi.Olspi, lspi.Oklspi, lspi.Aolspi or lspi.WidthPopulation
        The policy (a population exports its selected member).
    directory : path
        An existing folder.
    name : str
        A C identifier: the files' names and the prefix of the functions and macros.
    exp : {"libm", "inline", "libmvec"}
        The kernel's exponential: the C library's ``exp`` (default); one written into the source,
        which compilers vectorise; or the C library's vector exp (glibc's libmvec on x86-64, the
        scalar exp elsewhere). See the module's notes; all agree to rounding.

    Returns
    -------
    (header, source) : paths of the two files written.
    """
    if hasattr(agent, "policy") and hasattr(agent, "members"):
        agent = agent.policy
    if not isinstance(getattr(agent, "_agent", None), _core.OnlineAgent):
        raise ValueError(f"agent: expected an lspi agent, got {type(agent).__name__}")
    core: Any = agent._agent  # an Olspi, Oklspi or Aolspi of the core
    if core.name != "olspi" and core.dictionary_parameters.kernel != "gaussian":
        # The generated code evaluates (34); a compact kernel's policy would come out wrong.
        raise ValueError(f"agent: the C export writes the Gaussian kernel (34) only; this agent's kernel is "
                         f"{core.dictionary_parameters.kernel!r}")
    if core.name == "oklspi" and not core.actions.is_discrete:
        # The generated OKLSPI code takes the argmax over a discrete set; the interval's ascents
        # (gaussian_sum_argmax.hpp) are not written out in C.
        raise ValueError("agent: the C export writes OKLSPI with a discrete action set only; this agent's actions "
                         "are an interval (continuous-action OKLSPI)")
    _check_name(name)
    if exp not in EXP_KINDS:
        raise ValueError(f"exp: expected one of {', '.join(map(repr, EXP_KINDS))}, got {exp!r}")
    folder = os.fspath(directory)
    if not os.path.isdir(folder):
        raise ValueError(f"directory: {folder!r} is not a folder")
    kind, d = core.name, int(core.state_dim)
    space: Any = core.actions
    theta = np.asarray(core.theta, dtype=np.float64)
    sigma = np.asarray(core.sigma, dtype=np.float64)
    points = np.asarray(core.centers if kind == "olspi" else core.dictionary, dtype=np.float64)
    n, upper = points.shape[0], name.upper()
    body: List[str] = [f"/* Greedy policy exported by lspi {_core.__version__} ({kind}); generated, do not edit. */",
                       f'#include "{name}.h"', "", "#include <math.h>"]
    # the inline exp only where there is a kernel to evaluate (an unused static function is a warning)
    if exp == "inline" and n:
        body += ["#include <float.h>", "#include <stdint.h>", "#include <string.h>", _INLINE_EXP]
    elif exp == "libmvec" and n:
        body += [_LIBMVEC_EXP]
    else:
        body += [""]
    if n:  # an empty dictionary needs no kernel: Q is 0 everywhere
        body += [f"static const double {name}_half_inverse_sigma[{sigma.size}] = {_array(0.5 / sigma)};",
                 # one row per coordinate (the points as columns): the kernel loop runs over the
                 # entries, contiguous, and vectorises (with a vector exp) like the library's
                 f"static const double {name}_points[{points.shape[1]}][{n}] = {_array(points.T)};"]
    if space.is_discrete:
        values = np.asarray(space.values, dtype=np.float64)
        body.append(f"static const double {name}_actions[{values.size}] = {_array(values)};")
        body += ["", "/* Position of `action` in the action set, or -1. */",
                 f"static int {name}_index(double action) {{", "  int j;",
                 f"  for (j = 0; j < {values.size}; ++j)", f"    if ({name}_actions[j] == action) return j;",
                 "  return -1;", "}"]
    # k_l = exp(-sum_i (x_l,i - p_i)^2 / (2 sigma_i)) (34), coordinate by coordinate over all entries
    kernel = ["  {", "    int l, i;", f"    for (l = 0; l < {n}; ++l) k[l] = 0.0;",
              f"    for (i = 0; i < {points.shape[1]}; ++i)", f"      for (l = 0; l < {n}; ++l) {{",
              f"        const double t = {name}_points[i][l] - point[i];",
              f"        k[l] += t * t * {name}_half_inverse_sigma[i];", "      }",
              *([f"    for (l = 0; l < {n}; ++l) {{",
                 "      k[l] = lspi_exp_nonpositive(-k[l]); /* 0 below exp(-708), as the library */", "    }"]
                if exp == "inline" else
                [f"    for (l = 0; l + LSPI_LANES <= {n}; l += LSPI_LANES) LSPI_VEXP(k + l);",
                 f"    for (; l < {n}; ++l) k[l] = exp(-k[l]);",
                 f"    for (l = 0; l < {n}; ++l)",
                 "      if (k[l] < 3.307553003638408e-308) k[l] = 0.0; /* 0 below exp(-708), as the library */"]
                if exp == "libmvec" else
                [f"    for (l = 0; l < {n}; ++l) {{", "      k[l] = exp(-k[l]);",
                 "      if (k[l] < 3.307553003638408e-308) k[l] = 0.0; /* 0 below exp(-708), as the library */",
                 "    }"]),
              "  }"]
    if kind == "oklspi":
        if n:
            body.append(f"static const double {name}_theta[{n}] = {_array(theta)};")
        body += ["",
                 "/* Q([s; u]) = sum_l theta_l k([s; u], x_l) (8). */",
                 f"static double {name}_joint_q(const double point[{d + 1}]) {{"]
        if n:
            body += [f"  double k[{n}], q = 0.0;", "  int l;", *kernel,
                     f"  for (l = 0; l < {n}; ++l) q += k[l] * {name}_theta[l];", "  return q;", "}"]
        else:
            body += ["  (void)point;", "  return 0.0;", "}"]
        body += ["", f"double {name}_q(const double state[{upper}_STATE_DIM], double action) {{",
                 f"  double point[{d + 1}];", "  int i;", f"  if ({name}_index(action) < 0) return NAN;",
                 f"  for (i = 0; i < {d}; ++i) point[i] = state[i];", f"  point[{d}] = action;",
                 f"  return {name}_joint_q(point);", "}", "",
                 f"double {name}_greedy(const double state[{upper}_STATE_DIM]) {{",
                 f"  double point[{d + 1}], best_q = 0.0;", "  int i, j, best = 0;",
                 f"  for (i = 0; i < {d}; ++i) point[i] = state[i];",
                 f"  for (j = 0; j < {values.size}; ++j) {{", "    double q;", f"    point[{d}] = {name}_actions[j];",
                 f"    q = {name}_joint_q(point);", "    if (j == 0 || q > best_q) { /* ties: the first action */",
                 "      best_q = q;", "      best = j;", "    }", "  }", f"  return {name}_actions[best];", "}"]
    else:
        terms = len(space.values) if space.is_discrete else int(space.M) + 1
        if n:
            # by action term (column j holds theta[l*P + j] over the entries l): each coefficient
            # is one contiguous dot product with the kernel vector
            body.append(f"static const double {name}_theta[{terms}][{n}] = {_array(theta.reshape(n, terms).T)};")
        if not space.is_discrete:
            body.append(_CHEBYSHEV_ARGMAX)
        body += ["", "/* The coefficients of Q(s, .) in the action basis: c_j = sum_l k_l(s) theta[l][j] (7). */",
                 f"static void {name}_coefficients(const double point[{d}], double c[{terms}]) {{", "  int j;",
                 f"  for (j = 0; j < {terms}; ++j) c[j] = 0.0;"]
        if n:
            # Four partial sums per coefficient, added in a fixed order: the chain of dependent
            # additions is four times shorter (and vectorises) without any licence to reassociate.
            body += ["  {", f"    double k[{n}];", "    int l;", *["  " + line for line in kernel],
                     f"    for (j = 0; j < {terms}; ++j) {{", "      double s0 = 0.0, s1 = 0.0, s2 = 0.0, s3 = 0.0;",
                     f"      const double *t = {name}_theta[j];",
                     f"      for (l = 0; l + 4 <= {n}; l += 4) {{",
                     "        s0 += k[l] * t[l];", "        s1 += k[l + 1] * t[l + 1];",
                     "        s2 += k[l + 2] * t[l + 2];", "        s3 += k[l + 3] * t[l + 3];", "      }",
                     f"      for (; l < {n}; ++l) s0 += k[l] * t[l];", "      c[j] = (s0 + s1) + (s2 + s3);", "    }",
                     "  }", "}"]
        else:
            body += ["  (void)point;", "}"]
        body += ["", f"double {name}_q(const double state[{upper}_STATE_DIM], double action) {{",
                 f"  double c[{terms}];", f"  {name}_coefficients(state, c);"]
        if space.is_discrete:
            body += ["  {", f"    const int j = {name}_index(action);", "    return j < 0 ? NAN : c[j];", "  }", "}"]
            greedy = ["  {", "    int best = 0, i;", f"    for (i = 1; i < {terms}; ++i)",
                      "      if (c[i] > c[best]) best = i; /* ties: the first action */",
                      f"    return {name}_actions[best];", "  }", "}"]
        else:
            low, high = float(space.low), float(space.high)
            body += [f"  if (!(action >= {low!r} && action <= {high!r})) return NAN;",
                     f"  return lspi_series(c, {terms}, 2.0 * (action - {low!r}) / ({high!r} - {low!r}) - 1.0);", "}"]
            greedy = ["  {", f"    const double a = {low!r} + 0.5 * (lspi_chebyshev_argmax(c, {terms}) + 1.0) * "
                      f"({high!r} - {low!r});", f"    return a < {low!r} ? {low!r} : (a > {high!r} ? {high!r} : a);",
                      "  }", "}"]
        body += ["", f"double {name}_greedy(const double state[{upper}_STATE_DIM]) {{", f"  double c[{terms}];",
                 f"  {name}_coefficients(state, c);", *greedy]
    header = "\n".join([
        f"/* Greedy policy exported by lspi {_core.__version__}: {kind}, {n} basis functions. C99, no heap. */",
        f"#ifndef LSPI_EXPORT_{upper}_H", f"#define LSPI_EXPORT_{upper}_H", "", "#ifdef __cplusplus",
        'extern "C" {', "#endif", "",
        f"#define {upper}_STATE_DIM {d}", "",
        f"/* The greedy action (1) for `state` ({d} finite values, in the agent's order; not checked: a NaN",
        "   state gives an arbitrary action). No heap; the kernel vector lives on the stack (one double",
        "   per basis function). */",
        f"double {name}_greedy(const double state[{upper}_STATE_DIM]);",
        "/* Q(s, a) = phi(s, a)^T theta (3); NaN for an action outside the agent's action set. */",
        f"double {name}_q(const double state[{upper}_STATE_DIM], double action);", "",
        "#ifdef __cplusplus", "}", "#endif", "", f"#endif /* LSPI_EXPORT_{upper}_H */", ""])
    header_path = os.path.join(folder, f"{name}.h")
    source_path = os.path.join(folder, f"{name}.c")
    with replaced(header_path, "w") as header_file, replaced(source_path, "w") as source_file:
        header_file.write(header)  # both replaced only if both were written
        source_file.write("\n".join(body) + "\n")
    return header_path, source_path
