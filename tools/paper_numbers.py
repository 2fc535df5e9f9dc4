"""The paper's numbers (Alcantarilla & Woodford, ../shared/paper/noise-models-stereo-vo.tex), in one table for
tools/reproduce.py and tools/sensitivity.py (each entry as the paper's tables give it), and the arguments every study
script takes."""

PAPER = {
    # Table: initialisation only, KITTI (t_err %, r_err deg/m).
    "init_kitti": {"msac": (2.78, 10.69e-3), "acransac": (2.85, 10.49e-3)},
    # The best refined run and LIBVISO2 on KITTI and New Tsukuba (t_err %, r_err deg/m).
    "best_refine_kitti": (0.84, 2.27e-3), "best_refine_tsukuba": (2.95, 6.48e-3),
    "viso2_kitti": (2.41, 9.71e-3), "viso2_tsukuba": (4.03, 9.69e-3),
    # The improvement 100 (A_motion / A_refined - 1) of refinement: (BA t, BA r, BA + noise t, BA + noise r).
    "improve_kitti": {"ransac": (95.83, 182.61, 116.09, 213.59), "ransac(T=2.79)": (95.91, 166.79, 106.45, 207.39),
                      "msac": (129.59, 256.32, 167.85, 284.58), "mlesac": (122.81, 227.01, 126.78, 291.59),
                      "acransac": (114.13, 203.96, 131.76, 237.45)},
    "improve_tsukuba": {"ransac": (1.77, 1.83, 7.81, 6.64), "ransac(T=2.79)": (1.74, 0.94, 10.76, 9.72),
                        "msac": (1.18, 1.82, 4.89, 2.44), "mlesac": (3.01, 0.53, 16.00, 15.29),
                        "erode": (0.00, 1.63, 3.22, 5.53), "acransac": (1.00, 1.38, 2.37, 2.01)},
}

# The paper's initialisers, each with the options that make it (RANSAC at the chi-square 95% threshold too).
INITS = [("ransac", {}), ("ransac(T=2.79)", {"threshold": "2.79"}), ("msac", {}), ("mlesac", {}), ("amlesac", {}),
         ("acransac", {}), ("erode", {})]

# The paper's BA improvement on KITTI (translation, rotation): the smallest over the initialisers, and MSAC's.
PAPER_BA_MIN = tuple(min(v[k] for v in PAPER["improve_kitti"].values()) for k in (0, 1))
PAPER_BA_MSAC = PAPER["improve_kitti"]["msac"][:2]


def add_study_arguments(ap):
    """The arguments every study script takes (reproduce.py, sensitivity.py)."""
    ap.add_argument("--noisevo", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--report", default=None)
    import os
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 2)
