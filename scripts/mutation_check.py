#!/usr/bin/env python3
"""Mutation check: small deliberate bugs, one at a time, in a copy of the source; each must be caught by a test.

    bash scripts/mutation_check.sh [NAME ...]      # all mutations, or the named ones

The copy is build/mutation/src (the working tree's tracked and new files), built once in build/mutation/build
(release, tests on, ccache); for each mutation the one edit is made, the build is incremental, and the tests named
for it run (a CTest regex). When none of them fails, the whole default tier runs before the verdict NONE. The
table (MUTATION, FILE, THE TEST THAT CAUGHT IT or NONE) goes to stdout and build/mutation/report.md; exit 1 when
a mutation was not caught or an edit no longer applies (its text is not found exactly once). A labelled tier
(docs/development.md#mutation-check), not the default CI run: about 20-40 minutes on 2 cores.
"""
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = os.path.join(ROOT, "build", "mutation")
SRC = os.path.join(WORK, "src")
BUILD = os.path.join(WORK, "build")

# name, file, text, its replacement, the CTest regex of the tests meant to catch it.
MUTATIONS = [
    ("stopping-exact-as-standard", "estimators/robust/hypothesise_and_test.h",
     "options.stopping == StoppingRule::kExact\n", "false\n", r"^StoppingRule\."),
    ("kitti-per-length-no-180-over-pi", "sim/eval/kitti_metric.cc",
     "pl.r_err_deg_per_m = 180.0 / M_PI * pl.r_err_deg_per_m / pl.segments;",
     "pl.r_err_deg_per_m = pl.r_err_deg_per_m / pl.segments;", r"^KittiMetric\."),
    ("kit-ci-quantile-one-sided", "sim/testing/known_answers.cc",
     "students_t_distribution<double>(n - 1), 0.5 + 0.5 * level)",
     "students_t_distribution<double>(n - 1), level)", r"^TestingKit\."),
    ("msac-outlier-cost-half", "estimators/robust/threshold_sums.h",
     "c[k] += sq[i + k] < t2 ? sq[i + k] : t2;", "c[k] += sq[i + k] < t2 ? sq[i + k] : 0.5 * t2;",
     r"^(ScorerFormulas|FusedScore|Initialise|LocalOptimisation)\."),
    ("two-view-classification-T-not-T2", "estimators/refine/refine.cc",
     "const double t2 = threshold_px * threshold_px;", "const double t2 = threshold_px;",
     r"^(Refine|TwoView|Classification)"),
    ("ransac-weights-ignored", "estimators/robust/threshold_sums.h",
     "weight += sq[i] < t2 ? 0.0 : w[i];", "weight += sq[i] < t2 ? 0.0 : 1.0;", r"^(ScorerFormulas|Initialise)\."),
    ("ransac-inlier-at-threshold", "estimators/robust/threshold_sums.h",
     "for (int i = i0; i < i1; ++i) inliers += sq[i] < t2;", "for (int i = i0; i < i1; ++i) inliers += sq[i] <= t2;",
     r"^ScorerFormulas\."),
    ("mlesac-gaussian-normalisation", "estimators/robust/scorers.cc",
     "log_ratio_offset_ = log_nu_ - 1.5 * kLog2Pi", "log_ratio_offset_ = log_nu_ - 1.0 * kLog2Pi",
     r"^(ScorerFormulas|Initialise)\."),
    ("amlesac-covariance-over-n", "estimators/robust/scorers.cc",
     "    next /= sz;\n", "    next /= r.n;\n", r"^(Initialise|ScorerFormulas)\."),
    ("acransac-dimension-2", "estimators/robust/scorers.cc",
     "(q - ns_) * (log_alpha0_ + 3.0 * std::log10(radius + DBL_EPSILON));",
     "(q - ns_) * (log_alpha0_ + 2.0 * std::log10(radius + DBL_EPSILON));", r"^(AcRansac|ScorerFormulas)\."),
    ("magsac-quantile-095", "estimators/robust/magsac.cc",
     "boost::math::chi_squared(3.0), 0.99)", "boost::math::chi_squared(3.0), 0.95)", r"^(Magsac|ScorerFormulas)"),
    ("erode-cauchy-weight", "estimators/robust/erode.cc",
     "const double omega = m.weight[i] / std::sqrt(1.0 + e.squaredNorm() / b2);",
     "const double omega = m.weight[i] / (1.0 + e.squaredNorm() / b2);", r"^Erode\."),
    ("sprt-threshold-no-log", "estimators/robust/sprt.h",
     "for (int i = 0; i < 20; ++i) a_ = k + 1 + std::log(a_);", "for (int i = 0; i < 20; ++i) a_ = k + 1;",
     r"^(Sprt|Prosac)"),
    ("degenerate-consensus-unchecked", "estimators/robust/initialise.cc",
     "return lambda(2) > 0 && lambda(1) > 1e-10 * lambda(2);", "return lambda(2) > 0;",
     r"^(edge_inputs_test|Initialise\.)"),
    ("crlb-information-sigma-not-sigma2", "sim/inlier_noise.cc",
     "return s * s / InformationFactor() * sigma_;", "return s / InformationFactor() * sigma_;",
     r"^(CramerRao|PairCramerRao|Crlb|TestingKit)"),
    ("kitti-segment-end-inclusive", "sim/eval/kitti_metric.cc",
     "if (dist[i] > dist[first_frame] + length)", "if (dist[i] >= dist[first_frame] + length)", r"^KittiMetric\."),
    ("noise-em-cauchy-weight", "estimators/refine/noise_kernel.cc",
     "V4 tau = (nu + dim) / (nu + m);", "V4 tau = (nu + 1.0) / (nu + m);", r"^(Refine|Kernels|InlierNoise|BaNoise)"),
    ("sweep-ci-quantile-normal", "sim/eval/statistics.cc",
     "students_t_distribution<double>(dof), 0.975);", "students_t_distribution<double>(dof), 0.95);",
     r"^sweep_test$"),
    ("reader-poses-column-major", "tools/io/kitti_files.cc",
     "for (int i = 0; i < 12; ++i) Rt(i / 4, i % 4) = v[i];", "for (int i = 0; i < 12; ++i) Rt(i % 3, i / 3) = v[i];",
     r"^(Io|Kitti|cli_test|edge_inputs_test)"),
    ("reader-calib-twice-accepted", "tools/io/kitti_files.cc",
     "    if (first_line > 0)\n", "    if (first_line < 0)\n", r"^(Io|edge_inputs_test)"),
    ("reader-matches-repeated-column", "tools/io/matches_csv.cc",
     "if (!name.empty() && std::find(seen.begin(), seen.end(), name) != seen.end())",
     "if (name.empty() && std::find(seen.begin(), seen.end(), name) != seen.end())", r"^(Io|edge_inputs_test)"),
    ("triangulation-depth-from-f-only", "estimators/geometry/stereo_rig.cc",
     "const double depth = f * baseline / disparity;", "const double depth = f * baseline / (disparity + 0.01);",
     r"^(Geometry|StereoRig|Initialise\.)"),
    ("viso2-weight-offset", "estimators/kernels/prepared_matches.h",
     "return 1.0 / (std::abs(ul - cx) / std::abs(cx) + 0.05);", "return 1.0 / (std::abs(ul - cx) / std::abs(cx) + 0.5);",
     r"^(Viso2|Initialise|Weights)"),
    # Issue 37: the places an outside set of mutations got through, and the newer code (divergence, window, twin,
    # option table, readers, command line).
    ("vo-prior-never-handed", "estimators/vo/stereo_vo.cc",
     "k > 1 ? &previous_motion : nullptr", "nullptr", r"^Vo\."),
    ("propagated-covariance-rows-unwhitened", "estimators/refine/pair_lm.cc",
     "(*rows)[i].row_whitening = whitening(i);", "(*rows)[i].row_whitening = Eigen::Matrix3d::Identity();",
     r"^Refine\.Propagated"),
    ("viso2-jacobian-right-image-no-baseline", "estimators/robust/viso2.cc",
     "f * iz, 0, -f * (Yc.x() - rig.baseline) * iz2,", "f * iz, 0, -f * Yc.x() * iz2,", r"^Viso2\."),
    ("viso2-inlier-test-v-once", "estimators/robust/viso2.cc",
     "z_curr.y() - p.y(), z_curr.z() - p.z());", "z_curr.y() - p.y(), 0.0);", r"^Viso2\."),
    ("sprt-survival-ignored", "estimators/robust/hypothesise_and_test.h",
     "const double survival = sprt ? sprt->GoodModelSurvival() : 1.0;", "const double survival = 1.0;",
     r"^(HypothesiseAndTest|Sprt|Prosac)"),
    ("prosac-growth-budget-ignored", "estimators/robust/prosac.cc",
     "best = std::min(best, std::max(k, static_cast<int>(std::min<double>(growth[n], budget))));",
     "best = std::min(best, k);", r"^Prosac\."),
    ("amlesac-stopping-trusts-gamma", "estimators/robust/scorers.h",
     "return std::min(s.gamma, static_cast<double>(s.nominal_inliers) / n);",
     "return std::max(s.gamma, static_cast<double>(s.nominal_inliers) / n);", r"^ScorerFormulas\."),
    ("divergence-test-off", "estimators/refine/refine.cc",
     "if (2 * r.support_refined < r.support_start) {", "if (r.support_refined < 0) {", r"^Refine\."),
    ("window-spans-a-failed-pair", "estimators/vo/sliding_window.cc",
     "first = std::max(first, unlinked_frame_);", "first = std::max(first, 0 * unlinked_frame_);",
     r"^SlidingWindow\."),
    ("kitti-length-shorter-than-a-step", "sim/eval/kitti_metric.cc",
     "pl.shorter_than_a_step = !SpansAStep(length, longest_step);", "pl.shorter_than_a_step = false;",
     r"^KittiMetric\."),
    ("ci-from-one-sample-zero", "sim/eval/statistics.cc",
     "s.ci = n > 1 ? T975(n - 1) * s.sd / std::sqrt(n) : NAN;", "s.ci = n > 1 ? T975(n - 1) * s.sd / std::sqrt(n) : 0.0;",
     r"^edge_inputs_test$"),
    ("sequence-gap-ends-the-sequence", "tools/io/sequence_folder.cc",
     "  if (count == last) return count;\n", "  return count;\n", r"^edge_inputs_test$"),
    ("seed-past-2-64-clamped", "tools/command_flags.cc",
     "if (error == std::errc::result_out_of_range)", "if (error == std::errc::invalid_argument)",
     r"^edge_inputs_test$"),
    ("confidence-without-adaptive-accepted", "estimators/options/estimator_options.cc",
     "  for (const auto& setting : a.needs)\n    if (!Holds(setting, o))",
     "  for (const auto& setting : a.needs)\n    if (false && !Holds(setting, o))", r"^(edge_inputs_test|OptionTable\.)"),
    ("applicability-or-when-ignored", "estimators/options/estimator_options.cc",
     "    if (Holds(setting, o)) return \"\";", "    if (false && Holds(setting, o)) return \"\";", r"^(edge_inputs_test|OptionTable\.)"),
    ("track-length-not-carried", "tools/frontend_commands.h",
     "curr_length[c] = prev_length[p] + 1;", "curr_length[c] = 1;", r"^tracks_real_test$"),
    ("erode-iterations-ignored", "estimators/robust/initialise.cc",
     "o.iterations ? *o.iterations : o.erode_max_iterations", "o.erode_max_iterations", r"^edge_inputs_test$"),
    ("twin-share-of-no-gap-printed", "tools/cmd_twin.cc",
     "Fixed(twin_stats.mean, 4) + \",\" + FixedOrEmpty(share, 4)", "Fixed(twin_stats.mean, 4) + \",\" + Fixed(share, 4)",
     r"^twin_cli_test$"),
    ("twin-identical-factor-resampled", "tools/cmd_twin.cc",
     "  if (FactorIsTheTwins(factor, twin, ref)) return twin;\n", "\n", r"^twin_cli_test$"),
    ("staging-of-a-killed-run-kept", "tools/io/atomic_file.cc",
     "WriterIsGone(name, prefix.size() + t.size())", "!WriterIsGone(name, 0)", r"^edge_inputs_test$"),
    ("twin-outlier-kind-threshold", "sim/eval/twin_fit.cc",
     "r(1) * r(1) + r(4) * r(4) > 0.7 * norm * norm", "r(1) * r(1) + r(4) * r(4) > 0.3 * norm * norm",
     r"^TwinGeometry\."),
    ("tracked-row-noise-without-episodes", "sim/simulator.cc",
     "m.prev = truth.clean_prev + noise_.Draw(truth.clean_prev, c.episode_prev_factor, prev_rng);",
     "m.prev = truth.clean_prev + noise_.Draw(truth.clean_prev, 1.0, prev_rng);", r"^Simulator\."),
    # Issue 40: New Tsukuba's track reading and the stereo patch test.
    ("tsukuba-track-midpoint-by-default", "tools/frontend/kitti_dataset.cc",
     "origin == TsukubaTrackOrigin::kBaselineMidpoint ? -0.5 * baseline_m : 0.0",
     "origin == TsukubaTrackOrigin::kBaselineMidpoint ? -0.5 * baseline_m : -0.5 * baseline_m",
     r"^(TsukubaReader|TsukubaConvention|cli_real_images_test)"),
    ("stereo-ncc-window-off-centre", "tools/frontend/stereo_frontend.cc",
     "cv::Point2f(static_cast<float>(ur), static_cast<float>(v)), b,",
     "cv::Point2f(static_cast<float>(ur + 2), static_cast<float>(v)), b,",
     r"^(Frontend\.StereoNcc|cli_real_images_test)"),
    # Issue 39: the table's ranges, the protocols and the configuration-name parser.
    ("value-range-open-end-closed", "estimators/geometry/value_range.h",
     "(hi_open ? v < hi : v <= hi)", "(v <= hi)", r"^OptionTable\."),
    ("protocol-overrides-given-options", "estimators/options/estimator_options.cc",
     "if (std::find(given.begin(), given.end(), setting.first) == given.end())", "if (true)", r"^OptionTable\."),
    ("name-without-propagated-keeps-auto", "estimators/options/estimator_options.cc",
     "if (shown != propagates) {", "if (shown && !propagates) {", r"^(OptionTable|ConfigurationNames)\."),
]


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)


def copy_source():
    files = run(["git", "ls-files", "-co", "--exclude-standard"], cwd=ROOT).stdout.split("\n")
    for f in files:
        if not f or f.startswith("build/") or f.startswith("results/"):
            continue
        src, dst = os.path.join(ROOT, f), os.path.join(SRC, f)
        if not os.path.isfile(src):
            continue
        os.makedirs(os.path.dirname(dst), exist_ok=True)
        if not os.path.exists(dst) or open(src, "rb").read() != open(dst, "rb").read():
            # A fresh modification time, not the source's: an object rebuilt by an earlier run's mutation can be
            # newer than the source's own time, and the build would keep the stale object.
            shutil.copy(src, dst)
    # A file the tree no longer has leaves the copy too (a deleted source would still be globbed and built).
    keep = {f for f in files if f}
    for folder, _, names in os.walk(SRC):
        for name in names:
            rel = os.path.relpath(os.path.join(folder, name), SRC)
            if rel not in keep and not rel.startswith(("build" + os.sep, "results" + os.sep)):
                os.remove(os.path.join(folder, name))
    # The copy sees the real data where the project does: SOURCE/../shared/data.
    shared = os.path.join(WORK, "shared")
    if not os.path.exists(shared) and os.path.isdir(os.path.join(ROOT, "..", "shared")):
        os.symlink(os.path.realpath(os.path.join(ROOT, "..", "shared")), shared)


def build():
    r = run(["cmake", "--build", BUILD, "-j", str(os.cpu_count() or 2)])
    return r.returncode == 0, r.stdout


def failing_tests(regex):
    args = ["ctest", "--test-dir", BUILD, "-j", str(os.cpu_count() or 2), "--timeout", "900"]
    if regex:
        args += ["-R", regex]
    else:
        args += ["-LE", "long"]
    r = run(args)
    failed = re.findall(r"^\s*\d+ - (\S+) \(", r.stdout, re.M)
    ran = re.search(r"tests passed, \d+ tests failed out of (\d+)", r.stdout)
    return failed, int(ran.group(1)) if ran else 0


def main(names):
    os.makedirs(SRC, exist_ok=True)
    copy_source()
    env = dict(os.environ, CCACHE_BASEDIR=WORK)
    os.environ.update(env)
    if not os.path.exists(os.path.join(BUILD, "CMakeCache.txt")):
        r = run(["cmake", "-S", SRC, "-B", BUILD, "-G", "Ninja", "-DCMAKE_BUILD_TYPE=Release",
                 "-DNOISEVO_SHARED_DATA=" + os.path.join(WORK, "shared", "data")])
        if r.returncode:
            sys.exit("mutation_check: configure failed:\n" + r.stdout[-3000:])
    ok, out = build()
    if not ok:
        sys.exit("mutation_check: the unmutated copy does not build:\n" + out[-3000:])
    rows, bad = [], 0
    for name, path, old, new, tests in MUTATIONS:
        if names and name not in names:
            continue
        target = os.path.join(SRC, path)
        original = open(target).read()
        start = time.time()
        if original.count(old) != 1:
            rows.append((name, path, "EDIT DOES NOT APPLY (%d matches)" % original.count(old), 0))
            bad += 1
            continue
        open(target, "w").write(original.replace(old, new))
        try:
            ok, out = build()
            if not ok:
                verdict = "does not compile"  # the compiler catches it: reported, not counted as caught by a test
            else:
                failed, ran = failing_tests(tests)
                if not failed:
                    failed, ran = failing_tests(None)
                verdict = ", ".join(failed[:4]) + (" (+%d)" % (len(failed) - 4) if len(failed) > 4 else "") \
                    if failed else "NONE"
        finally:
            open(target, "w").write(original)
        if verdict in ("NONE", "does not compile"):
            bad += 1
        rows.append((name, path, verdict, time.time() - start))
        print("%-36s %-44s %s (%.0f s)" % (name, path, verdict, time.time() - start), flush=True)
    build()  # leave the copy built unmutated
    report = ["| mutation | file | caught by |", "|---|---|---|"]
    report += ["| %s | `%s` | %s |" % (n, p, v) for n, p, v, _ in rows]
    open(os.path.join(WORK, "report.md"), "w").write("\n".join(report) + "\n")
    print("\n".join(report))
    print("mutation_check: %d mutations, %d not caught" % (len(rows), bad))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(set(sys.argv[1:])))
