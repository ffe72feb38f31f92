"""Modulated photothermal radiometry (MPR): measurement model and inverse analysis.

Pipeline: :mod:`~granheat.mpr.case` (the stack, source, surface and detector as frozen
dataclasses, read from TOML) -> :mod:`~granheat.mpr.impedance` (thermal quadrupoles across the
layers, pure functions) -> :mod:`~granheat.mpr.forward` (Fourier synthesis along the wall:
the surface-temperature phasor).

Its face (imported lazily: ``granheat mpr fit`` loads no figure or FV code) holds the names
a user needs: the case, sweeps, the forward model, the fit and its result, sensitivities,
lock-in, calibration, campaigns and figures.
"""

from granheat.faces import lazy_face

__getattr__, __dir__, __all__ = lazy_face(__name__, {
    "calibration": ("DetectorCalibration", "FluxCalibration", "calibrate_detector"),
    "campaign": ("read_manifest", "run_campaign"),
    "case": ("Bed", "Case", "Detector", "Layer", "Source", "Surface", "case_to_toml",
             "read_case"),
    "fit": ("FitResult", "Parameter", "fit_sweep", "model_phasor"),
    "forward": ("Sweep", "surface_profile", "surface_temperature_phasor", "sweep"),
    "fv_reference": ("FVResolution", "SurfaceProfile", "fv_surface_profile",
                     "fv_surface_temperature_phasor", "plot_surface_profile"),
    "layered_bed": ("apparent_parameters", "layered_case", "seen_by_mpr"),
    "lockin": ("LockinResult", "SineFit", "sine_fit"),
    "plots": ("plot_fit", "plot_sweeps"),
    "presets": ("paper_case",),
    "sensitivity": ("Sensitivity", "plot_sensitivity", "sensitivities"),
    "sweep_data": ("SweepData", "SweepMetadata", "read_sweep", "sweep_from_phasor",
                   "write_sweep"),
})
