"""Virtual vertical-stiffness test of the HLFS 220/70B16 FE tire on rigid ground.

Inflates the coarse tire, presses it on rigid ground to the load, and identifies k_tot from
the record with ``identify`` (as a measured record would be). Run:

    NUMBA_NUM_THREADS=2 python examples/fe_vertical_stiffness.py [pressure_kPa] [load_N]

(about 2 minutes on 2 cores for the coarse mesh).
"""

from __future__ import annotations

import sys


def main(pressure_kPa: float = 193.0, load_N: float = 6000.0, mesh: str = "coarse") -> dict:
    """Run the test; return ``k_tot_N_per_m`` (rig fit and identify), the energy-balance
    errors and the record."""
    from fe_backend.rigs import VerticalStiffnessRig
    from fe_backend.tire.model import hlfs_tire
    from identify.procedures import from_record

    out = VerticalStiffnessRig(pressure_Pa=pressure_kPa * 1e3, load_N=load_N).run(hlfs_tire(mesh))
    ident = from_record(out["record"])
    return {"k_tot_N_per_m": ident.value["k_tot"], "k_tot_rig_fit_N_per_m": out["k_tot_N_per_m"],
            "k_tot_secant_N_per_m": ident.details["k_tot_secant"],
            "energy_balance_error_1": max(out["run"]["energy_balance_error_inflation_1"],
                                          out["run"]["energy_balance_error_loading_1"]),
            "record": out["record"], "run": out["run"]}


if __name__ == "__main__":
    args = [float(a) for a in sys.argv[1:3]]
    res = main(*args)
    print(f"k_tot = {res['k_tot_N_per_m'] / 1e3:.1f} N/mm (secant at the load "
          f"{res['k_tot_secant_N_per_m'] / 1e3:.1f} N/mm; measured HLFS: 250 N/mm), energy "
          f"balance error {res['energy_balance_error_1']:.1e}")
