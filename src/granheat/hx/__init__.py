"""Wall-to-bed heat transfer of a moving packed bed: from measured k_eff and D_air to a channel.

Pipeline position: the last stage (design). It takes the bed's effective conductivity and
the near-wall gas gap D_air (R_NW = D_air/k_air, Sec. 1 of the paper) and predicts the
wall-to-bed coefficient h(x), the bulk temperature and the outlet temperature of plug flow
between plates or in a tube, and sizes channels for a duty. See docs/hx.md.

Its face (imported lazily: the rating needs scipy) holds the design, the rating, sizing,
the sensitivity to D_air and k_eff, design files and figures.
"""

from granheat.faces import lazy_face

__getattr__, __dir__, __all__ = lazy_face(__name__, {
    "channel": ("Bed", "Channel", "Design", "Flow", "NearWall", "Rating", "Wall",
                "material_bed", "rate", "with_count", "with_length"),
    "design": ("DesignFile", "read_design"),
    "figures": ("plot_heat_transfer_coefficient", "plot_sensitivity", "plot_temperature"),
    "sensitivity": ("Sensitivity", "SensitivityCase", "default_gaps"),
    "sizing": ("Sizing", "size", "target_temperature"),
})
