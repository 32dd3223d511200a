"""identify: rigid-ring and soil parameters from test records.

Estimators (:mod:`identify.signals`, :mod:`identify.spectra`, :mod:`identify.slopes`,
:mod:`identify.soil`, :mod:`identify.kalman`) work on plain SI arrays and return frozen result
objects with values and standard errors; :mod:`identify.procedures` maps each virtual test of
the reference study to its parameters.

Public names are re-exported lazily (on first attribute access) so that importing the package,
as the ``rigidring`` command line does, stays instant.
"""

from __future__ import annotations

from rigidring._lazy import lazy_exports

_EXPORTS = {
    "identify.signals": (
        "IdentificationError", "FreeDecayResult", "FreeDecaySummary", "TwoPeakResult",
        "log_decrement", "damped_sine_fit", "two_peak", "free_decay", "find_extrema",
        "check_series",
    ),
    "identify.spectra": ("Spectrum", "SpectralPeak", "amplitude_spectrum", "spectral_peak",
                         "first_mode"),
    "identify.slopes": ("SlopeResult", "linear_range_slope", "slope_at_zero", "slip_ratio",
                        "secant_stiffness"),
    "identify.soil": ("BekkerResult", "MohrCoulombResult", "JanosiResult", "bekker_fit",
                      "mohr_coulomb_fit", "janosi_fit"),
    "identify.kalman": ("ukf_free_decay",),
    "identify.procedures": (
        "ProcedureResult", "steady_mean", "split_step_release", "vertical_stiffness_ramp",
        "drum_cleat_first_mode", "rotational_step_release", "translational_step_release",
        "camber_step_release", "lateral_stiffness_rigid", "lateral_stiffness_soil",
        "soil_vertical_stiffness", "longitudinal_slip_sweep", "cornering_sweep",
        "rolling_resistance", "rolling_resistance_multipass", "pressure_sinkage", "shear_box",
        "RECORD_KINDS", "from_record",
    ),
    "identify.derive": ("derive_tables", "study_inputs", "to_study_rows", "DerivationWarning"),
    "identify.audit": ("audit_tables", "AuditReport", "Finding", "study_masses", "study_rig"),
}

__getattr__, __dir__, __all__ = lazy_exports(__name__, _EXPORTS)
