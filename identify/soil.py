"""Soil parameters: Bekker pressure-sinkage moduli, Mohr-Coulomb strength, Janosi shear modulus.

* Bekker (1969): ``p = (k_c / b + k_phi) z^n`` for a plate of width (or circular radius) ``b``.
  ``k_c`` is in N/m^(n+1) and ``k_phi`` in N/m^(n+2) (their SI unit depends on ``n``); with SI
  ``p`` (Pa), ``z`` (m) and ``b`` (m) the fit returns them in those units. With one plate size
  only ``k_eq = k_c / b + k_phi`` (N/m^(n+2)) and ``n`` are identifiable; two or more sizes
  separate ``k_c`` from ``k_phi``.
* Mohr-Coulomb: ``tau_max = c + sigma tan(phi)`` from the peak shear stresses of shear-box
  runs at several normal stresses, or from their ultimate stresses
  (:func:`ultimate_shear_stress`: the mean over the last part of the shear displacement, the
  strength of a sand that shows no peak, read without the scatter of a stick-slip record).
* Janosi and Hanamoto (1961): ``tau = tau_max (1 - exp(-j / K))``, ``K`` the shear
  deformation modulus (m) from a shear stress - shear displacement curve.

All standard errors are from the linearised least-squares covariance ``s^2 (J^T J)^-1``.

References
----------
Bekker, M.G. (1969). Introduction to terrain-vehicle systems. University of Michigan Press.
Janosi, Z., Hanamoto, B. (1961). The analytical determination of drawbar pull as a function of
slip for tracked vehicles in deformable soils. Proc. 1st ISTVS conference, Turin.
Wong, J.Y. (2008). Theory of ground vehicles, 4th ed., Sec. 2.2-2.3.
Sharifi, M. (2020), Eq. 4-1 to 4-4.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from identify.signals import IdentificationError

__all__ = [
    "BekkerResult",
    "MohrCoulombResult",
    "JanosiResult",
    "bekker_fit",
    "mohr_coulomb_fit",
    "janosi_fit",
    "UltimateShearStress",
    "ultimate_shear_stress",
    "SingularFitError",
]


class SingularFitError(IdentificationError):
    """The data do not determine the fit's parameters (an ill-conditioned normal matrix)."""


def _arr(v, name):
    a = np.asarray(v, dtype=float).ravel()
    bad = ~np.isfinite(a)
    if bad.any():
        i = int(np.argmax(bad))
        raise IdentificationError(f"{name} has a non-finite value at index {i}: {a[i]!r}")
    return a


def _cov(J, r, npar):
    n = r.size
    s2 = float(r @ r) / max(n - npar, 1)
    try:
        return np.linalg.inv(J.T @ J) * s2, math.sqrt(s2)
    except np.linalg.LinAlgError:
        raise IdentificationError("the fit is singular: the data do not determine the parameters") from None


@dataclass(frozen=True)
class BekkerResult:
    """Bekker pressure-sinkage parameters (SI).

    ``n`` (1) and ``n_std``; ``k_c`` (N/m^(n+1)) and ``k_phi`` (N/m^(n+2)) with standard
    errors, or ``None`` when only one plate size was tested; ``k_eq`` (N/m^(n+2)) per plate
    size ``b_m`` (m). ``identifiable`` names what the data determine.
    """

    n: float
    n_std: float
    k_c: float | None
    k_c_std: float | None
    k_phi: float | None
    k_phi_std: float | None
    b_m: tuple
    k_eq: tuple
    k_eq_std: tuple
    residual_std_Pa: float
    identifiable: str

    def pressure(self, z_m, b_m: float):
        """Pressure (Pa) at sinkage ``z_m`` (m) under a plate of size ``b_m`` (m)."""
        if self.k_c is None:
            if not any(abs(b_m - b) < 1e-12 for b in self.b_m):
                raise IdentificationError(
                    "k_c and k_phi were not separated (one plate size): the pressure can only be "
                    f"predicted for b = {self.b_m[0]} m"
                )
            k = self.k_eq[0]
        else:
            k = self.k_c / b_m + self.k_phi
        return k * np.asarray(z_m, dtype=float) ** self.n

    def as_dict(self) -> dict:
        return {
            "n": self.n, "n_std": self.n_std,
            "k_c_N_per_m_n1": self.k_c, "k_c_N_per_m_n1_std": self.k_c_std,
            "k_phi_N_per_m_n2": self.k_phi, "k_phi_N_per_m_n2_std": self.k_phi_std,
            "b_m": list(self.b_m), "k_eq_N_per_m_n2": list(self.k_eq),
            "k_eq_N_per_m_n2_std": list(self.k_eq_std),
            "residual_std_Pa": self.residual_std_Pa, "identifiable": self.identifiable,
        }


def bekker_fit(plates, *, n0: float = 0.8) -> BekkerResult:
    """Fit ``p = (k_c / b + k_phi) z^n`` to pressure-sinkage data of one or more plate sizes.

    Parameters
    ----------
    plates : sequence of (b_m, z_m, p_Pa)
        Per plate: its width or circular radius ``b`` (m), and arrays of sinkage ``z`` (m) and
        pressure ``p`` (Pa). Points with ``z <= 0`` or ``p <= 0`` carry no information on
        ``n`` and are dropped.
    n0 : float
        Starting exponent.

    Returns
    -------
    BekkerResult
        With one plate size, ``k_c`` and ``k_phi`` are ``None`` and ``identifiable`` says that
        only ``k_eq = k_c / b + k_phi`` and ``n`` are determined.

    Raises
    ------
    IdentificationError
        Fewer than 3 usable points per plate, non-positive plate size, NaN.
    """
    from scipy.optimize import least_squares

    bs, zs, ps, grp = [], [], [], []
    for g, item in enumerate(plates):
        try:
            b, z, p = item
        except (TypeError, ValueError):
            raise IdentificationError(f"plate {g}: expected (b_m, z_m, p_Pa), got {item!r}") from None
        b = float(b)
        if not (math.isfinite(b) and b > 0):
            raise IdentificationError(f"plate {g}: size b must be > 0 m, got {b!r}")
        z, p = _arr(z, f"plate {g} sinkage z_m"), _arr(p, f"plate {g} pressure p_Pa")
        if z.size != p.size:
            raise IdentificationError(f"plate {g}: {z.size} sinkages but {p.size} pressures")
        keep = (z > 0) & (p > 0)
        if keep.sum() < 3:
            raise IdentificationError(f"plate {g}: {int(keep.sum())} points with z > 0 and p > 0, need 3")
        bs.append(b)
        zs.append(z[keep])
        ps.append(p[keep])
        grp.append(np.full(int(keep.sum()), g))
    if not bs:
        raise IdentificationError("no plate data given")
    z = np.concatenate(zs)
    p = np.concatenate(ps)
    g = np.concatenate(grp)
    ub = sorted(set(bs))
    b_of = np.asarray(bs)[g]
    pscale = float(np.max(p))
    if len(ub) == 1:
        # k_eq and n; log-linear start
        n_s, lk = np.polyfit(np.log(z), np.log(p), 1)

        def model(th):
            return th[0] * z ** th[1]

        def jac(th):
            return np.column_stack([z ** th[1], th[0] * z ** th[1] * np.log(z)])

        th0 = np.array([math.exp(lk), n_s])
        sol = least_squares(lambda th: (model(th) - p) / pscale, th0,
                            jac=lambda th: jac(th) / pscale, method="lm", x_scale="jac")
        th = sol.x
        cov, s = _cov(jac(th), model(th) - p, 2)
        return BekkerResult(
            n=float(th[1]), n_std=float(math.sqrt(cov[1, 1])), k_c=None, k_c_std=None,
            k_phi=None, k_phi_std=None, b_m=(ub[0],), k_eq=(float(th[0]),),
            k_eq_std=(float(math.sqrt(cov[0, 0])),), residual_std_Pa=s,
            identifiable=("one plate size: only k_eq = k_c/b + k_phi and n are identifiable; "
                          "test two or more plate sizes to separate k_c and k_phi"),
        )
    # several sizes: start from per-plate log fits with a common n
    n_s = float(np.polyfit(np.log(z), np.log(p) , 1)[0])
    keq0 = np.array([np.exp(np.mean(np.log(p[b_of == b]) - n_s * np.log(z[b_of == b]))) for b in ub])
    kc0, kphi0 = np.polyfit(1.0 / np.asarray(ub), keq0, 1)

    def model(th):
        return (th[0] / b_of + th[1]) * z ** th[2]

    def jac(th):
        zn = z ** th[2]
        return np.column_stack([zn / b_of, zn, (th[0] / b_of + th[1]) * zn * np.log(z)])

    th0 = np.array([kc0, kphi0, n_s])
    sol = least_squares(lambda th: (model(th) - p) / pscale, th0,
                        jac=lambda th: jac(th) / pscale, method="lm", x_scale="jac")
    th = sol.x
    cov, s = _cov(jac(th), model(th) - p, 3)
    keq, keq_s = [], []
    for b in ub:
        gvec = np.array([1.0 / b, 1.0, 0.0])
        keq.append(float(th[0] / b + th[1]))
        keq_s.append(float(math.sqrt(gvec @ cov @ gvec)))
    return BekkerResult(
        n=float(th[2]), n_std=float(math.sqrt(cov[2, 2])),
        k_c=float(th[0]), k_c_std=float(math.sqrt(cov[0, 0])),
        k_phi=float(th[1]), k_phi_std=float(math.sqrt(cov[1, 1])),
        b_m=tuple(ub), k_eq=tuple(keq), k_eq_std=tuple(keq_s), residual_std_Pa=s,
        identifiable=f"{len(ub)} plate sizes: k_c, k_phi and n identifiable",
    )


@dataclass(frozen=True)
class MohrCoulombResult:
    """Mohr-Coulomb strength: cohesion ``c`` (Pa), friction angle ``phi`` (rad), standard
    errors, the correlation of ``c`` and ``tan(phi)``, and the residual degrees of freedom
    ``dof`` (with few runs, use a Student-t quantile for intervals: 2.78 for dof = 4)."""

    c: float
    c_std: float
    phi: float
    phi_std: float
    corr_c_tanphi: float
    n_points: int
    dof: int = 0

    def as_dict(self) -> dict:
        return {
            "c_Pa": self.c, "c_Pa_std": self.c_std,
            "phi_rad": self.phi, "phi_rad_std": self.phi_std,
            "phi_deg": math.degrees(self.phi), "phi_deg_std": math.degrees(self.phi_std),
            "corr_c_tanphi": self.corr_c_tanphi, "n_points": self.n_points, "dof": self.dof,
        }


def mohr_coulomb_fit(sigma_Pa, tau_max_Pa) -> MohrCoulombResult:
    """Fit ``tau_max = c + sigma tan(phi)`` by least squares.

    Parameters
    ----------
    sigma_Pa : array_like (Pa)
        Normal stresses of the shear-box runs.
    tau_max_Pa : array_like (Pa)
        Peak (or residual) shear stresses.

    Raises
    ------
    IdentificationError
        Fewer than 3 runs, or fewer than 2 distinct normal stresses.
    """
    s = _arr(sigma_Pa, "sigma_Pa")
    t = _arr(tau_max_Pa, "tau_max_Pa")
    if s.size != t.size:
        raise IdentificationError(f"{s.size} normal stresses but {t.size} shear stresses")
    if s.size < 3 or np.unique(s).size < 2:
        raise IdentificationError("Mohr-Coulomb fit needs at least 3 runs at 2 or more normal stresses")
    X = np.column_stack([np.ones_like(s), s])
    coef, *_ = np.linalg.lstsq(X, t, rcond=None)
    cov, _ = _cov(X, t - X @ coef, 2)
    c, tp = float(coef[0]), float(coef[1])
    phi = math.atan(tp)
    return MohrCoulombResult(
        c=c, c_std=float(math.sqrt(cov[0, 0])), phi=phi,
        phi_std=float(math.sqrt(cov[1, 1]) / (1 + tp * tp)),
        corr_c_tanphi=float(cov[0, 1] / math.sqrt(cov[0, 0] * cov[1, 1])) if cov[0, 0] > 0 and cov[1, 1] > 0 else 0.0,
        n_points=int(s.size),
        dof=int(s.size - 2),
    )


@dataclass(frozen=True)
class UltimateShearStress:
    """Mean shear and normal stress (Pa) over the last part of a shear-box record, the shear
    stress's standard deviation there (Pa) and the number of samples averaged."""

    tau: float
    sigma: float
    tau_std: float
    n_samples: int


def ultimate_shear_stress(displacement_m, tau_Pa, sigma_Pa, *,
                          from_fraction: float = 0.5) -> UltimateShearStress:
    """Ultimate strength of one shear-box run: the mean shear stress ``tau_Pa`` and normal
    stress ``sigma_Pa`` over the samples whose shear displacement is at least
    ``from_fraction`` (1, in (0, 1)) of the largest one.

    A loose sand (or a perfectly plastic soil with psi = 0) has no peak: its shear stress
    rises to a plateau, and the plateau is its strength. The maximum of a record that
    oscillates about the plateau (stick-slip of the sheared band) is the plateau plus the
    oscillation; at low normal stress that excess reads as cohesion. Measured on the LETE
    card of :mod:`fe_backend.soil.calibrate` (25 kPa, 20 mm spacing): peak 23.2 kPa, plateau
    18.3 +- 2.2 kPa, Davis's closed form 17.9 kPa.

    Raises
    ------
    IdentificationError
        Arrays of different lengths, a fraction outside (0, 1), or no displacement.
    """
    d = _arr(displacement_m, "displacement_m")
    t = _arr(tau_Pa, "tau_Pa")
    s = _arr(sigma_Pa, "sigma_Pa")
    if not d.size == t.size == s.size:
        raise IdentificationError(f"ultimate_shear_stress: {d.size} displacements, {t.size} "
                                  f"shear and {s.size} normal stresses; expected equal lengths")
    if not 0.0 < from_fraction < 1.0:
        raise IdentificationError(f"ultimate_shear_stress: from_fraction must be in (0, 1), got "
                                  f"{from_fraction!r}")
    if d.max() <= 0.0:
        raise IdentificationError("ultimate_shear_stress: the record has no shear "
                                  "displacement > 0 m")
    sel = d >= from_fraction * d.max()
    return UltimateShearStress(float(t[sel].mean()), float(s[sel].mean()),
                               float(t[sel].std()), int(sel.sum()))


@dataclass(frozen=True)
class JanosiResult:
    """Janosi-Hanamoto shear curve: modulus ``K`` (m), ``tau_max`` (Pa), standard errors."""

    K: float
    K_std: float
    tau_max: float
    tau_max_std: float
    tau_max_fixed: bool

    def as_dict(self) -> dict:
        return {"K_m": self.K, "K_m_std": self.K_std, "tau_max_Pa": self.tau_max,
                "tau_max_Pa_std": self.tau_max_std, "tau_max_fixed": self.tau_max_fixed}


def janosi_fit(j_m, tau_Pa, *, tau_max_Pa: float | None = None) -> JanosiResult:
    """Fit ``tau = tau_max (1 - exp(-j / K))`` to a shear stress - displacement curve.

    Parameters
    ----------
    j_m : array_like (m)
        Shear displacement, from 0.
    tau_Pa : array_like (Pa)
        Shear stress.
    tau_max_Pa : float (Pa), optional
        Fix ``tau_max`` (e.g. from Mohr-Coulomb); otherwise it is fitted with ``K``.

    Raises
    ------
    IdentificationError
        Fewer than 4 points, no rise, or a fit that does not converge;
        :class:`SingularFitError` where the curve does not determine the parameters.
    """
    from scipy.optimize import least_squares

    j = _arr(j_m, "j_m")
    tau = _arr(tau_Pa, "tau_Pa")
    if j.size != tau.size:
        raise IdentificationError(f"{j.size} displacements but {tau.size} stresses")
    if j.size < 4:
        raise IdentificationError("Janosi fit needs at least 4 points")
    tm0 = float(np.max(tau)) if tau_max_Pa is None else float(tau_max_Pa)
    if not tm0 > 0:
        raise IdentificationError("shear stress never rises above 0")
    # K start: displacement where tau reaches 63 % of its maximum
    above = np.flatnonzero(tau >= 0.632 * tm0)
    K0 = float(j[above[0]]) if above.size and j[above[0]] > 0 else float(np.ptp(j)) / 5
    if not K0 > 0:
        raise IdentificationError("shear displacement does not increase")
    scale = tm0
    if tau_max_Pa is None:
        def model(th):
            return th[0] * (1 - np.exp(-j / th[1]))

        def jac(th):
            e = np.exp(-j / th[1])
            return np.column_stack([1 - e, -th[0] * e * j / th[1] ** 2])

        th0 = np.array([tm0, K0])
    else:
        def model(th):
            return tm0 * (1 - np.exp(-j / th[0]))

        def jac(th):
            e = np.exp(-j / th[0])
            return np.column_stack([-tm0 * e * j / th[0] ** 2])

        th0 = np.array([K0])
    sol = least_squares(lambda th: (model(th) - tau) / scale, th0,
                        jac=lambda th: jac(th) / scale, method="lm", x_scale="jac")
    if not sol.success:
        raise IdentificationError(f"Janosi fit did not converge: {sol.message}")
    th = sol.x
    J = jac(th)
    jtj = J.T @ J
    d = np.sqrt(np.diag(jtj))
    well_posed = bool(np.all(d > 0) and np.linalg.cond(jtj / np.outer(d, d)) < 1e10)
    var = np.full(th.size, np.nan)
    if well_posed:  # an exactly singular J^T J makes inv raise (numpy >= 2.3), not return inf
        cov, _ = _cov(J, model(th) - tau, th.size)
        var = np.diag(cov)
    if not (well_posed and np.all(np.isfinite(th)) and np.all(np.isfinite(var))
            and np.all(var >= 0)):
        # e.g. a curve still rising at the end of the travel: tau_max and K grow together
        raise SingularFitError(
            f"Janosi fit is singular (K {th[-1]:.4g} m): the curve does not bend over within "
            f"the travel ({np.ptp(j):.4g} m), so K{' and tau_max' if tau_max_Pa is None else ''}"
            " are not determined; fix tau_max (tau_max_Pa)")
    if tau_max_Pa is None:
        return JanosiResult(float(th[1]), float(math.sqrt(cov[1, 1])), float(th[0]),
                            float(math.sqrt(cov[0, 0])), False)
    return JanosiResult(float(th[0]), float(math.sqrt(cov[0, 0])), tm0, 0.0, True)
