"""The paper's numbers, to compare against (provenance: Matuttis, Granular Matter 1998,
Tables 1, 3 and 4, as transcribed in docs/model.md "What the paper found").

The paper gives the dips of its simulated heaps in words only; the experiments' dips (Table 1,
Jotaki and Moriyama, cones built in the wedge sequence) are the pressure at the centre in % of
the maximum, i.e. the same ratio as ``p0_over_max_*`` here.
"""

PAPER_HEAPS = (
    {"protocol": "wedge", "spec": "4x5", "angle_deg": 23.0, "height_m": 0.14,
     "n_particles": 2600, "particles_per_bin": 14, "dip": "small"},
    {"protocol": "wedge", "spec": "4x4-5.5", "angle_deg": 24.0, "height_m": 0.17,
     "n_particles": 4000, "particles_per_bin": 15, "dip": "clear"},
    {"protocol": "wedge", "spec": "2-5.5x2-5.5", "angle_deg": 28.0, "height_m": 0.08,
     "n_particles": 2000, "particles_per_bin": 12, "dip": "strongest"},
    {"protocol": "layered", "spec": "4x4-5.5", "angle_deg": 32.0, "height_m": 0.17,
     "n_particles": 3400, "particles_per_bin": 10, "dip": "very small"},
)

EXPERIMENTS = (  # Table 1: material, centre pressure / maximum, angle of repose (deg)
    {"material": "GB 708", "p0_over_max": 0.81, "angle_deg": 22.5},
    {"material": "GB 733", "p0_over_max": 0.60, "angle_deg": 22.7},
    {"material": "sea sand", "p0_over_max": 0.77, "angle_deg": 33.6},
    {"material": "rape seed", "p0_over_max": 0.87, "angle_deg": 24.9},
)


def paper_heap(protocol: str, spec: str | None) -> dict | None:
    """The paper's heap with this protocol and particle spec, or None."""
    for h in PAPER_HEAPS:
        if h["protocol"] == protocol and h["spec"] == spec:
            return h
    return None


# The parameters of the paper's heaps (its Appendix A and Sec. 2; docs/model.md), as the study's
# runs.csv names them (postprocess.compare.PARAMETER_COLUMNS), and the release rate, which the
# paper does not give, at this project's default. A configuration's label names the parameters
# in which it differs from these.
PAPER_PARAMETERS = {"drop_height_m": 0.40, "release_speed_m_s": 0.2, "release_rate_per_s": 200.0,
                    "gamma_n": 0.5, "mu": 0.6, "Y_N_m": 1e7}
