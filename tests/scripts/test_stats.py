"""vmcs.stats (python/vmcs/stats.py) against values computed independently (run by CTest).

Usage: PYTHONPATH=build/python /usr/bin/python3 test_stats.py SOURCE_DIR
(the package's analysis modules; not its compiled extension: CTest sets PYTHONPATH,
tests/scripts/CMakeLists.txt).
Hand-worked examples (the arithmetic is in the comments), closed formulas typed as
literals, and cross-checks against statsmodels / scipy routines the module does not use
(SurvfuncRight, survdiff, proportion_confint, f_oneway, quad). Synthetic data only.
"""
import math
import os
import sys
import unittest
import warnings

import numpy as np

from vmcs import stats as vs

SRC = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "..", "..")

# The 6-run example used by several tests: times 1, 2, 2+, 3, 4+, 5 (+ = censored).
T6 = [1, 2, 2, 3, 4, 5]
E6 = [True, True, False, True, False, True]


class Wilson(unittest.TestCase):
    def test_14_of_30(self):
        # p = 14/30 = 0.466667, z = 1.959964, z^2 = 3.841459
        # denominator 1 + z^2/n = 1.128049; centre (p + z^2/(2n)) / 1.128049 = 0.530691 / 1.128049 = 0.470450
        # half width z/1.128049 * sqrt(p(1-p)/n + z^2/(4n^2)) = 1.737482 * sqrt(0.009363368) = 0.168127
        # -> [0.470450 - 0.168127, 0.470450 + 0.168127] = [0.302324, 0.638577]
        p, lo, hi = vs.wilson(14, 30)
        self.assertAlmostEqual(p, 14 / 30, places=12)
        self.assertAlmostEqual(lo, 0.302324, places=6)
        self.assertAlmostEqual(hi, 0.638577, places=6)

    def test_against_statsmodels_and_edges(self):
        from statsmodels.stats.proportion import proportion_confint
        for k, n in [(0, 10), (10, 10), (3, 7), (29, 30)]:
            _, lo, hi = vs.wilson(k, n)
            slo, shi = proportion_confint(k, n, alpha=0.05, method="wilson")
            self.assertAlmostEqual(lo, slo, places=10)
            self.assertAlmostEqual(hi, shi, places=10)
        self.assertEqual(vs.wilson(0, 0), (None, 0.0, 1.0))
        self.assertEqual(vs.wilson(0, 10)[1], 0.0)  # k = 0: lower bound exactly 0
        with self.assertRaises(ValueError):
            vs.wilson(5, 3)


class KaplanMeier(unittest.TestCase):
    def test_hand_table(self):
        # t   n_i d_i  S(t)                      Greenwood sum d/(n(n-d))
        # 1   6   1    5/6           = 0.833333  1/30                     = 0.033333
        # 2   5   1    5/6*4/5 = 2/3 = 0.666667  1/30 + 1/20 = 1/12       = 0.083333
        #              (the censoring at 2 is still at risk at 2)
        # 3   3   1    2/3*2/3 = 4/9 = 0.444444  1/12 + 1/6 = 1/4
        # 4+  (censored: leaves the risk set)
        # 5   1   1    0                          inf
        # se = S sqrt(gw): 5/6 sqrt(1/30) = 0.152145, 2/3 sqrt(1/12) = 0.192450, 4/9 * 1/2 = 0.222222
        km = vs.kaplan_meier(T6, E6)
        np.testing.assert_allclose(km["time"], [1, 2, 3, 5])
        np.testing.assert_allclose(km["n_risk"], [6, 5, 3, 1])
        np.testing.assert_allclose(km["n_event"], [1, 1, 1, 1])
        np.testing.assert_allclose(km["survival"], [5 / 6, 2 / 3, 4 / 9, 0.0], atol=1e-12)
        np.testing.assert_allclose(km["greenwood"][:3], [1 / 30, 1 / 12, 1 / 4], atol=1e-12)
        self.assertTrue(np.isinf(km["greenwood"][3]))
        np.testing.assert_allclose(km["se"], [0.152145, 0.192450, 0.222222, 0.0], atol=1e-6)
        # log-log interval at t = 3: log S = ln(4/9) = -0.810930, se_theta = sqrt(1/4)/0.810930 = 0.616576,
        # lower = S^exp(+z se_theta) = (4/9)^exp(1.208467) = (4/9)^3.348274 = 0.066187
        # upper = S^exp(-z se_theta) = (4/9)^(1/3.348274) = (4/9)^0.298661 = 0.784908
        self.assertAlmostEqual(km["lo"][2], 0.066187, places=5)
        self.assertAlmostEqual(km["hi"][2], 0.784908, places=5)
        # plain interval at t = 3: 4/9 -/+ 1.959964 * 2/9 = 0.444444 -/+ 0.435548 = [0.008897, 0.879992]
        kp = vs.kaplan_meier(T6, E6, ci="plain")
        self.assertAlmostEqual(kp["lo"][2], 0.008897, places=5)
        self.assertAlmostEqual(kp["hi"][2], 0.879992, places=5)
        # the step function: 1 before the first event, right-continuous
        self.assertEqual(vs.km_survival_at(km, 0.5), 1.0)
        self.assertAlmostEqual(vs.km_survival_at(km, 2.0), 2 / 3)
        self.assertAlmostEqual(vs.km_survival_at(km, 4.5), 4 / 9)

    def test_against_statsmodels(self):
        from statsmodels.duration.survfunc import SurvfuncRight
        rng = np.random.default_rng(3)
        for _ in range(5):
            t = np.round(rng.exponential(20, 40), 1)  # rounded: ties between events and censorings
            c = np.round(rng.uniform(5, 60, 40), 1)
            e = t <= c
            tt = np.minimum(t, c)
            km = vs.kaplan_meier(tt, e)
            sf = SurvfuncRight(tt, e.astype(float))
            np.testing.assert_allclose(km["time"], sf.surv_times)
            np.testing.assert_allclose(km["survival"], sf.surv_prob, atol=1e-12)
            pos = km["survival"] > 0
            np.testing.assert_allclose(km["se"][pos], sf.surv_prob_se[pos], rtol=1e-10)


class Median(unittest.TestCase):
    def test_hand(self):
        # S falls to <= 0.5 first at t = 3 (4/9); the log-log band: lower <= 0.5 first at t = 1 (0.273),
        # upper <= 0.5 first at t = 5 (0) -> CI [1, 5]
        self.assertEqual(vs.median(T6, E6), (3.0, 1.0, 5.0))
        # without censoring the median is the sample median: S = 0.5 on [2, 3) -> (2 + 3) / 2
        self.assertEqual(vs.median([4, 1, 3, 2], [True] * 4)[0], 2.5)
        self.assertEqual(vs.median([1, 2, 3, 4, 5], [True] * 5)[0], 3.0)
        # not reached: only one of four completes -> S = 0.75 at the end
        med, lo, hi = vs.median([10, 60, 60, 60], [True, False, False, False])
        self.assertIsNone(med)
        self.assertIsNone(hi)
        # a kaplan_meier() dict is accepted too
        self.assertEqual(vs.median(vs.kaplan_meier(T6, E6)), (3.0, 1.0, 5.0))

    def test_ci_against_statsmodels(self):
        # statsmodels' quantile_ci (SAS's Brookmeyer-Crowley, cloglog) on continuous data; 31 runs so
        # that S is never exactly 0.5 (there statsmodels takes the next event time, we the midpoint)
        from statsmodels.duration.survfunc import SurvfuncRight
        rng = np.random.default_rng(7)
        for _ in range(10):
            t = rng.exponential(20, 31)
            c = rng.uniform(10, 80, 31)
            e, tt = t <= c, np.minimum(t, c)
            sf = SurvfuncRight(tt, e.astype(float))
            self.assertFalse(np.any(np.isclose(sf.surv_prob, 0.5)))
            with warnings.catch_warnings(), np.errstate(all="ignore"):
                warnings.simplefilter("ignore")
                slo, shi = sf.quantile_ci(0.5, method="cloglog")
                slo_p, shi_p = sf.quantile_ci(0.5, method="linear")
            med, lo, hi = vs.median(tt, e)
            self.assertAlmostEqual(med, sf.quantile(0.5))
            self.assertAlmostEqual(lo, slo)
            self.assertEqual(hi if hi is not None else math.inf, shi)
            _, lo_p, hi_p = vs.median(tt, e, ci="plain")
            self.assertAlmostEqual(lo_p, slo_p)
            self.assertEqual(hi_p if hi_p is not None else math.inf, shi_p)


class Rmst(unittest.TestCase):
    def test_hand(self):
        # area under S on [0, 6]: 1*(1-0) + 5/6*(2-1) + 2/3*(3-2) + 4/9*(5-3) + 0*(6-5)
        #                        = 1 + 0.833333 + 0.666667 + 0.888889 = 3.388889 (= 61/18)
        # variance: A_i = area from t_i to 6: A_1 = 43/18, A_2 = 14/9, A_3 = 8/9, A_5 = 0
        #   (43/18)^2/30 + (14/9)^2/20 + (8/9)^2/6 = 0.190226 + 0.120988 + 0.131687 = 0.442901 -> se 0.665508
        est, se, lo, hi = vs.rmst(T6, E6, 6.0)
        self.assertAlmostEqual(est, 61 / 18, places=12)
        self.assertAlmostEqual(se, 0.665508, places=6)
        self.assertAlmostEqual(lo, 61 / 18 - 1.959964 * 0.665508, places=5)
        self.assertAlmostEqual(hi, 61 / 18 + 1.959964 * 0.665508, places=5)
        # tau inside the data: [0, 2.5] = 1 + 5/6 + 2/3 * 0.5
        self.assertAlmostEqual(vs.rmst(T6, E6, 2.5)[0], 1 + 5 / 6 + 1 / 3, places=12)

    def test_numerical_integration(self):
        from scipy.integrate import quad
        rng = np.random.default_rng(11)
        for _ in range(5):
            t = rng.exponential(25, 30)
            e = t < 60
            tt = np.minimum(t, 60.0)  # censored at the timeout, the common case
            km = vs.kaplan_meier(tt, e)
            area, _ = quad(lambda u: vs.km_survival_at(km, u), 0, 60, points=list(km["time"]), limit=200)
            self.assertAlmostEqual(vs.rmst(tt, e, 60.0)[0], area, places=6)
            # with everything capped at 60 s and no earlier censoring, RMST = mean(min(t, 60))
            self.assertAlmostEqual(vs.rmst(tt, e, 60.0)[0], float(np.mean(tt)), places=9)

    def test_uncensored_se_is_plug_in(self):
        # no censoring, tau >= max: Var(RMST) reduces to the plug-in variance of the mean, sum (x - xbar)^2 / n^2
        x = np.array([3.0, 7.0, 8.0, 12.0, 20.0])
        est, se, _, _ = vs.rmst(x, [True] * 5, 25.0)
        self.assertAlmostEqual(est, 10.0)
        self.assertAlmostEqual(se, math.sqrt(np.sum((x - 10.0) ** 2) / 25.0), places=12)
        # everything censored at tau: S = 1, RMST = tau with no uncertainty
        self.assertEqual(vs.rmst([60.0] * 4, [False] * 4, 60.0)[:2], (60.0, 0.0))


class Logrank(unittest.TestCase):
    # A: 1, 3, 5+   B: 2, 4, 6
    # t  n  n_A  d  d_A   E_A = d n_A/n   V = d (n_A/n)(1 - n_A/n)(n - d)/(n - 1)
    # 1  6  3    1  1     0.5             0.25
    # 2  5  2    1  0     0.4             0.24
    # 3  4  2    1  1     0.5             0.25
    # 4  3  1    1  0     1/3             2/9
    # 6  1  0    1  0     0               0
    # O_A - E_A = 2 - 1.733333 = 0.266667; V = 0.962222; chi2 = 0.071111 / 0.962222 = 0.073903
    # p = erfc(sqrt(chi2 / 2)) (chi-square with 1 df) = 0.785737
    def test_hand(self):
        chi2, p = vs.logrank([1, 3, 5], [True, True, False], [2, 4, 6], [True, True, True])
        self.assertAlmostEqual(chi2, (4 / 15) ** 2 / (0.25 + 0.24 + 0.25 + 2 / 9), places=12)
        self.assertAlmostEqual(chi2, 0.073903, places=6)
        self.assertAlmostEqual(p, 0.785737, places=6)
        # symmetric in the two samples
        self.assertAlmostEqual(vs.logrank([2, 4, 6], [1, 1, 1], [1, 3, 5], [1, 1, 0])[0], chi2, places=12)

    def test_against_survdiff(self):
        from statsmodels.duration.survfunc import survdiff
        rng = np.random.default_rng(5)
        for scale_b in (1.0, 1.5, 3.0):
            ta, tb = np.round(rng.exponential(15, 30), 1), np.round(rng.exponential(15 * scale_b, 30), 1)
            ea, eb = ta < 60, tb < 60
            ta, tb = np.minimum(ta, 60), np.minimum(tb, 60)
            chi2, p = vs.logrank(ta, ea, tb, eb)
            s_chi2, s_p = survdiff(np.r_[ta, tb], np.r_[ea, eb].astype(float), np.r_[np.zeros(30), np.ones(30)])
            self.assertAlmostEqual(chi2, s_chi2, places=9)
            self.assertAlmostEqual(p, s_p, places=9)

    def test_no_events(self):
        self.assertEqual(vs.logrank([60, 60], [False, False], [60], [False]), (None, None))


class Cox(unittest.TestCase):
    def test_strong_trend(self):
        # completion times shrink with x: the hazard grows with x -> coef > 0, highly significant
        rng = np.random.default_rng(2)
        x = np.repeat([5.0, 10.0, 20.0, 40.0], 30)
        t = rng.exponential(200.0 / x)
        e = t < 60
        coef, se, p = vs.cox_trend(np.minimum(t, 60), e, x)
        self.assertGreater(coef, 0)
        self.assertLess(p, 1e-6)
        self.assertGreater(se, 0)
        # the reverse covariate gives the reverse sign
        self.assertLess(vs.cox_trend(np.minimum(t, 60), e, -x)[0], 0)

    def test_against_partial_likelihood(self):
        # no ties: maximise the Cox partial log-likelihood by hand,
        # l(b) = sum_{events i} [b x_i - log sum_{j: t_j >= t_i} exp(b x_j)]
        from scipy.optimize import minimize_scalar
        rng = np.random.default_rng(9)
        x = rng.normal(size=60)
        t = rng.exponential(np.exp(-0.8 * x))
        c = rng.uniform(0, 3, 60)
        e, tt = t <= c, np.minimum(t, c)

        def nll(b):
            return -sum(b * x[i] - math.log(np.sum(np.exp(b * x[tt >= tt[i]]))) for i in np.nonzero(e)[0])

        b_hat = minimize_scalar(nll, bounds=(-5, 5), method="bounded", options={"xatol": 1e-10}).x
        h = 1e-4  # se from the observed information (numerical second derivative)
        se_hat = 1 / math.sqrt((nll(b_hat + h) - 2 * nll(b_hat) + nll(b_hat - h)) / h ** 2)
        coef, se, p = vs.cox_trend(tt, e, x)
        self.assertAlmostEqual(coef, b_hat, places=5)
        self.assertAlmostEqual(se, se_hat, places=4)
        self.assertAlmostEqual(p, math.erfc(abs(coef / se) / math.sqrt(2)), places=10)

    def test_undefined(self):
        self.assertEqual(vs.cox_trend([60, 60], [False, False], [1, 2]), (None, None, None))


class HacSlope(unittest.TestCase):
    def test_noise_free(self):
        t = np.arange(0, 100, 0.5)
        slope, lo, hi = vs.ols_slope_hac(t, 7.0 - 0.25 * t)
        self.assertAlmostEqual(slope, -0.25, places=10)
        self.assertAlmostEqual(lo, -0.25, places=8)
        self.assertAlmostEqual(hi, -0.25, places=8)

    def test_against_plain_ols_and_hand_newey_west(self):
        rng = np.random.default_rng(4)
        t = np.arange(300) * 0.1
        noise = np.convolve(rng.normal(size=320), np.ones(20) / 20, mode="valid")[:300]  # autocorrelated
        y = 50 + 1.5 * t + 10 * noise
        slope, lo, hi = vs.ols_slope_hac(t, y, maxlags=8)
        b = np.polyfit(t, y, 1)
        self.assertAlmostEqual(slope, b[0], places=10)
        # Newey-West by hand: X = [1, t], u = residuals, S = sum_l w_l (G_l + G_l'),
        # G_l = sum_i u_i u_{i-l} x_i x_{i-l}', w_l = 1 - l/(L+1) (w_0 = 1/2 for the doubled sum),
        # V = n/(n-k) (X'X)^-1 S (X'X)^-1
        X = np.column_stack([np.ones_like(t), t])
        u = y - X @ np.linalg.lstsq(X, y, rcond=None)[0]
        xu = X * u[:, None]
        L, n = 8, len(t)
        S = xu.T @ xu
        for lag in range(1, L + 1):
            G = xu[lag:].T @ xu[:-lag]
            S += (1 - lag / (L + 1)) * (G + G.T)
        XtXi = np.linalg.inv(X.T @ X)
        V = XtXi @ S @ XtXi * n / (n - 2)
        half = 1.959963984540054 * math.sqrt(V[1, 1])
        self.assertAlmostEqual(lo, b[0] - half, places=8)
        self.assertAlmostEqual(hi, b[0] + half, places=8)
        # the default maxlags is the rule of thumb int(4 (n/100)^(2/9)) = int(4 * 3^(2/9)) = 5 for n = 300
        self.assertEqual(vs.ols_slope_hac(t, y), vs.ols_slope_hac(t, y, maxlags=5))


class MeanCi(unittest.TestCase):
    def test_hand(self):
        # 1..5: mean 3, s = sqrt(2.5) = 1.581139, s/sqrt(5) = 0.707107, t_{0.975, 4} = 2.776445
        # half width 1.963243 -> [1.036757, 4.963243]
        m, lo, hi = vs.mean_ci([1, 2, 3, 4, 5])
        self.assertEqual(m, 3.0)
        self.assertAlmostEqual(lo, 1.036757, places=6)
        self.assertAlmostEqual(hi, 4.963243, places=6)
        self.assertEqual(vs.mean_ci([4.0]), (4.0, None, None))
        self.assertEqual(vs.mean_ci([]), (None, None, None))


class Bootstrap(unittest.TestCase):
    def setUp(self):
        rng = np.random.default_rng(0)
        self.groups = [[(float(t), bool(t < 50)) for t in rng.exponential(20, 30)],
                       [(float(t), bool(t < 50)) for t in rng.exponential(30, 30)]]

        def diff(groups):
            return float(np.mean([t for t, _ in groups[1]]) - np.mean([t for t, _ in groups[0]]))
        self.diff = diff

    def test_deterministic(self):
        a = vs.bootstrap_ci(self.diff, self.groups, n_boot=500, seed=42)
        b = vs.bootstrap_ci(self.diff, self.groups, n_boot=500, seed=42)
        c = vs.bootstrap_ci(self.diff, self.groups, n_boot=500, seed=43)
        self.assertEqual(a, b)
        self.assertNotEqual(a[1:], c[1:])
        self.assertEqual(a[0], c[0])  # the estimate does not depend on the draws
        self.assertEqual(a, vs.bootstrap_ci(self.diff, self.groups, n_boot=500, seed=np.random.default_rng(42)))

    def test_percentile_interval_close_to_normal_theory(self):
        # difference of two means: the percentile interval approaches est -/+ z sqrt(v1/n1 + v2/n2)
        est, lo, hi = vs.bootstrap_ci(self.diff, self.groups, n_boot=4000, seed=1)
        a = np.array([t for t, _ in self.groups[0]])
        b = np.array([t for t, _ in self.groups[1]])
        half = 1.96 * math.sqrt(a.var() / a.size + b.var() / b.size)
        self.assertAlmostEqual(est, b.mean() - a.mean(), places=12)
        self.assertLess(lo, est)
        self.assertGreater(hi, est)
        self.assertAlmostEqual((hi - lo) / (2 * half), 1.0, delta=0.1)

    def test_groups_resampled_independently_and_whole(self):
        seen = []

        def record(groups):
            seen.append([len(g) for g in groups])
            return 0.0
        vs.bootstrap_ci(record, [[(1, True)] * 3, [(2, False)] * 5], n_boot=4, seed=0)
        self.assertEqual(seen, [[3, 5]] * 5)  # the estimate, then 4 replicates, sizes kept


class SpreadAndDispersion(unittest.TestCase):
    def test_brown_forsythe_is_anova_on_median_deviations(self):
        from scipy.stats import f_oneway
        rng = np.random.default_rng(8)
        groups = [rng.normal(0, 1, 20), rng.normal(0, 3, 25), rng.normal(5, 2, 15)]
        stat, p = vs.brown_forsythe(groups)
        f, fp = f_oneway(*[np.abs(g - np.median(g)) for g in groups])
        self.assertAlmostEqual(stat, f, places=10)
        self.assertAlmostEqual(p, fp, places=10)
        self.assertLess(p, 0.05)
        self.assertEqual(vs.brown_forsythe([[1.0, 2.0], [3.0]]), (None, None))

    def test_iqr_and_cv(self):
        # 1..8: Q1 at position 0.25 * 7 = 1.75 -> 2.75, Q3 at 5.25 -> 6.25, IQR 3.5
        self.assertAlmostEqual(vs.iqr(range(1, 9)), 3.5)
        self.assertIsNone(vs.iqr([]))
        # 2,4,4,4,5,5,7,9: mean 5, population sd 2 -> CV 0.4
        self.assertAlmostEqual(vs.coefficient_of_variation([2, 4, 4, 4, 5, 5, 7, 9]), 0.4)
        self.assertIsNone(vs.coefficient_of_variation([0, 0, 0]))
        self.assertEqual(vs.coefficient_of_variation([3, 3, 3]), 0.0)


if __name__ == "__main__":
    unittest.main(argv=[sys.argv[0]], verbosity=1)
