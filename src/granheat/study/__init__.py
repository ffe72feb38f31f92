"""The paper's whole study in one pipeline: ``granheat reproduce``.

measurement sweeps -> fitted k_eff and D_air vs velocity and temperature (MPR);
DEM runs -> packing, contacts, fluctuations, diffusion -> predicted D_air (micromechanics);
DEM packings -> k_eff of bulk and near-wall samples (conduction); and the comparison that is
the paper's conclusion, with each claim's verdict computed from the data.

Its face (imported lazily) holds the study file, the run and the claims.
"""

from granheat.faces import lazy_face

__getattr__, __dir__, __all__ = lazy_face(__name__, {
    "claims": ("Claim", "all_claims", "conclusions"),
    "cluster": ("Cluster", "read_cluster"),
    "config": ("Study", "preset_study", "quick_version", "read_study"),
    "runner": ("StudyRun",),
})
