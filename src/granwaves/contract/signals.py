"""signals.nc's spec: what Fig. 1 and the Fig. 2 insets draw."""

from __future__ import annotations

import dataclasses

from granwaves.contract import units as U
from granwaves.contract.common import DATASET_ATTRS, from_run, run_coords
from granwaves.contract.records import FileSpec, Section
from granwaves.contract.records import attribute as _attr
from granwaves.contract.records import entry as _e
from granwaves.contract.run_file import RUN_VARIABLES, SIGNAL_LABEL_KEYS, SNAPSHOT
from granwaves.contract.spontaneous import SPONTANEOUS

SIGNALS = FileSpec(
    "signals.nc",
    "What Fig. 1 and the Fig. 2 insets draw: the reference run's snapshot and u_hat_z trace, "
    "the Fig. 1c autocorrelations (dim `c_run`) and every run's spectrum.",
    (Section("Coordinates", (
        _e("trace_strain", "trace_strain", "1", "gamma_dot t (nominal)", "of the trace"),
        _e("strain_lag", "strain_lag", "1", "gamma_dot tau (nominal shear rate)",
           "as spontaneous.nc"),
        _e("frequency", "frequency", "1", "omega / gamma_dot (nominal)", "as spontaneous.nc"),
        *run_coords("spontaneous", "run"),
        _e("c_run", "c_run", "1", "run path", "the runs of the Fig. 1c group and the reference"),
        *(_e(f"c_{k}", "c_run", e.units, e.long_name, "the spontaneous.nc variable that "
             "labels a Fig. 1c curve", family="c_<key>")
          for k in SIGNAL_LABEL_KEYS
          for e in [SPONTANEOUS.variable_entries()[k]]),
    )),
     Section("Signals", (
         *(dataclasses.replace(RUN_VARIABLES[n], meaning="the reference run's")
           for n in SNAPSHOT),
         _e("u_hat_z", "trace_strain", U.PAPER_VELOCITY,
            "u_hat_z(t): projection of u_z on sin(pi z/H)", "mode 1, first strains"),
         _e("autocorrelation", ("c_run", "strain_lag"), "1",
            "normalised autocorrelation C of u_hat_z", "Fig. 1c"),
         _e("psd", ("run", "frequency"), U.VELOCITY_SQUARED, "PSD D(omega) of u_hat_z",
            "Fig. 2 insets"),
         _e("psd_gaussian_fit", ("run", "frequency"), U.VELOCITY_SQUARED, "Gaussian fit of D",
            "Fig. 2 insets"),
     ))),
    (Section("Attributes", (
        *DATASET_ATTRS,
        _attr("reference_run", "", "path of the reference run", "figures.reference"),
        *(from_run(n, ()) for n in ("cell_length", "pressure", "shear_rate_nominal",
                                     "phi_bulk", "inertial_number")),
        _attr("gap_height", U.LENGTH, "H of the reference run", "gap_height"),
    )),),
)

