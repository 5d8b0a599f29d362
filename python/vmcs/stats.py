"""Statistics helpers for the reproduction of the paper's evaluation (no I/O).

Used by :mod:`vmcs.claims` (the verdict per paper claim), :mod:`vmcs.faults` and
:mod:`vmcs.report` (figures and the report). Only numpy, scipy and statsmodels: it imports
without the compiled extension (``import vmcs.stats`` in a notebook that only has results).

Conventions
-----------
* Survival data are two parallel sequences: ``times`` (seconds) and ``events`` (True when
  the mission completed at that time, False when it was censored, normally at the 60 s
  timeout). The "survival" S(t) is the fraction of missions *not yet completed* at t.
* Ties: at a time where events and censorings coincide, the events come first (the
  censored runs are still at risk at that time), the usual convention.
* Undefined results are ``None`` (never NaN): a median that is not reached, a confidence
  bound of a single value, a test without any event.
* Every random draw (the bootstrap) comes from a seeded ``numpy.random.Generator``.
* ``conf`` is the two-sided confidence level (0.95 = a 95 % interval).
"""
import math
import warnings

import numpy as np
from scipy import stats as _st

__all__ = ["wilson", "kaplan_meier", "km_survival_at", "median", "rmst", "logrank", "cox_trend",
           "ols_slope_hac", "mean_ci", "bootstrap_ci", "brown_forsythe", "iqr",
           "coefficient_of_variation"]


def _z(conf):
    """Two-sided normal quantile of @conf (1.959964 for 0.95)."""
    if not 0.0 < conf < 1.0:
        raise ValueError(f"conf must be in (0, 1), got {conf}")
    return float(_st.norm.ppf(0.5 + conf / 2.0))


def _survival_data(times, events):
    t = np.asarray(times, dtype=float).reshape(-1)
    e = np.asarray(events, dtype=bool).reshape(-1)
    if t.shape != e.shape:
        raise ValueError(f"times and events differ in length ({t.size} vs {e.size})")
    if not np.all(np.isfinite(t)) or np.any(t < 0):
        raise ValueError("times must be finite and non-negative")
    return t, e


def _none_if_nan(x):
    return None if x is None or not np.isfinite(x) else float(x)


# --------------------------------------------------------------------------- proportions

def wilson(k, n, conf=0.95):
    """Wilson score interval of a binomial proportion: (p, lo, hi) with p = k / n.

    lo, hi = (p + z^2/(2n) -/+ z sqrt(p(1-p)/n + z^2/(4n^2))) / (1 + z^2/n).
    With n = 0 the proportion is undefined: (None, 0.0, 1.0).
    """
    if n < 0 or k < 0 or k > n:
        raise ValueError(f"need 0 <= k <= n, got k={k}, n={n}")
    if n == 0:
        return None, 0.0, 1.0
    z = _z(conf)
    p = k / n
    denom = 1.0 + z * z / n
    centre = (p + z * z / (2 * n)) / denom
    half = z / denom * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return p, max(0.0, centre - half), min(1.0, centre + half)


# --------------------------------------------------------------------------- Kaplan-Meier

def kaplan_meier(times, events, conf=0.95, ci="log-log"):
    """Kaplan-Meier estimate of S(t) = P(not completed by t).

    Returns a dict of numpy arrays, one entry per distinct *event* time (ascending):
      ``time``      the event times t_i
      ``n_risk``    n_i, runs still running just before t_i (time >= t_i)
      ``n_event``   d_i, runs completing at t_i
      ``survival``  S(t_i) = prod_{j<=i} (1 - d_j / n_j)
      ``greenwood`` sum_{j<=i} d_j / (n_j (n_j - d_j)) (inf once n_j = d_j)
      ``se``        Greenwood standard error S(t_i) sqrt(greenwood)  (0 where S = 0)
      ``lo``, ``hi`` pointwise ``conf`` interval of S(t_i): ``ci="log-log"`` (default,
                    S^exp(+-z se_theta) with theta = log(-log S), se_theta = sqrt(gw)/|log S|)
                    or ``ci="plain"`` (S -/+ z se, clipped to [0, 1])
    and scalars ``n`` (runs), ``events`` (completions), ``max_time`` (largest observed
    time, event or censored), ``conf``, ``ci``.

    S is a right-continuous step function: S(t) = 1 for t < time[0] and survival[i] for
    time[i] <= t < time[i+1]; use km_survival_at() to evaluate it.
    """
    t, e = _survival_data(times, events)
    if ci not in ("log-log", "plain"):
        raise ValueError(f"ci must be 'log-log' or 'plain', got {ci!r}")
    ut = np.unique(t[e])
    ts = np.sort(t)
    te = np.sort(t[e])
    n_risk = (t.size - np.searchsorted(ts, ut, side="left")).astype(float)
    n_event = (np.searchsorted(te, ut, side="right") - np.searchsorted(te, ut, side="left")).astype(float)
    surv = np.cumprod(1.0 - n_event / n_risk) if ut.size else np.zeros(0)
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(n_risk > n_event, n_event / (n_risk * (n_risk - n_event)), np.inf)
    gw = np.cumsum(terms) if ut.size else np.zeros(0)
    with np.errstate(invalid="ignore"):
        se = np.where(surv > 0, surv * np.sqrt(gw), 0.0)
    z = _z(conf)
    if ci == "plain":
        lo = np.clip(surv - z * se, 0.0, 1.0)
        hi = np.clip(surv + z * se, 0.0, 1.0)
    else:
        lo = np.zeros_like(surv)
        hi = np.zeros_like(surv)
        pos = (surv > 0) & (surv < 1)
        with np.errstate(divide="ignore", invalid="ignore"):
            se_theta = np.sqrt(gw[pos]) / np.abs(np.log(surv[pos]))
        lo[pos] = surv[pos] ** np.exp(z * se_theta)
        hi[pos] = surv[pos] ** np.exp(-z * se_theta)
        one = surv >= 1  # cannot happen after an event; kept for completeness
        lo[one] = hi[one] = 1.0
    return {"time": ut, "n_risk": n_risk, "n_event": n_event, "survival": surv, "greenwood": gw,
            "se": se, "lo": lo, "hi": hi, "n": int(t.size), "events": int(np.count_nonzero(e)),
            "max_time": float(t.max()) if t.size else 0.0, "conf": conf, "ci": ci}


def km_survival_at(km, t, which="survival"):
    """The step function ``km[which]`` ("survival", "lo" or "hi") evaluated at time(s) t.

    1 before the first event time; beyond the last event the last value is carried on
    (it is only an estimate up to km["max_time"]).
    """
    tq = np.asarray(t, dtype=float)
    idx = np.searchsorted(km["time"], tq, side="right") - 1
    vals = np.concatenate([[1.0], km[which]])
    out = vals[idx + 1]
    return float(out) if out.ndim == 0 else out


def _first_time_at_or_below(time, values, p):
    idx = np.nonzero(values <= p + 1e-12)[0]
    return float(time[idx[0]]) if idx.size else None


def median(times, events=None, conf=0.95, ci="log-log"):
    """Kaplan-Meier median completion time with a Brookmeyer-Crowley ``conf`` interval.

    ``median(times, events)`` or ``median(km)`` with a kaplan_meier() dict. Returns
    (median, lo, hi); any of them None where undefined.

    * median: the smallest event time t with S(t) <= 0.5. When S equals 0.5 exactly on
      [t_i, t_{i+1}) the midpoint (t_i + t_{i+1}) / 2 is returned (so that, without
      censoring, it is the sample median); None if S never falls to 0.5 ("not reached").
    * CI (Brookmeyer & Crowley 1982, by inverting the pointwise CI of S, as R's survfit):
      lo = the first event time where the lower pointwise bound is <= 0.5, hi = the first
      event time where the upper bound is <= 0.5 (None: the interval is open above).
    """
    km = times if isinstance(times, dict) else kaplan_meier(times, events, conf=conf, ci=ci)
    tt, s = km["time"], km["survival"]
    med = None
    idx = np.nonzero(s <= 0.5 + 1e-12)[0]
    if idx.size:
        i = idx[0]
        med = float(tt[i])
        if abs(s[i] - 0.5) <= 1e-12 and i + 1 < tt.size:
            med = 0.5 * (tt[i] + tt[i + 1])
    lo = _first_time_at_or_below(tt, km["lo"], 0.5)
    hi = _first_time_at_or_below(tt, km["hi"], 0.5)
    return med, lo, hi


def rmst(times, events, tau, conf=0.95):
    """Restricted mean survival time: the area under the KM curve on [0, tau].

    Here the mean mission time when every run is capped at tau (the timeout): with no
    censoring before tau it equals mean(min(time, tau)). Returns (rmst, se, lo, hi):
    se from the Greenwood-type (delta method) variance
        Var = sum_{t_i <= tau} A_i^2 d_i / (n_i (n_i - d_i)),  A_i = int_{t_i}^{tau} S(u) du
    (a term with n_i = d_i has A_i = 0 and counts 0), lo/hi = rmst -/+ z se.
    If tau exceeds the largest observed time and that one is censored, S is carried on
    flat to tau (the usual extension; here the censoring time is the timeout = tau).
    An empty sample gives (None, None, None, None).
    """
    t, e = _survival_data(times, events)
    if t.size == 0:
        return None, None, None, None
    km = kaplan_meier(t, e, conf=conf)
    keep = km["time"] <= tau
    tt, s = km["time"][keep], km["survival"][keep]
    d, n = km["n_event"][keep], km["n_risk"][keep]
    knots = np.concatenate([[0.0], tt, [tau]])
    heights = np.concatenate([[1.0], s])
    areas = heights * np.diff(knots)          # area of each step, the last one up to tau
    est = float(areas.sum())
    tail = np.cumsum(areas[::-1])[::-1][1:]   # A_i = area from t_i to tau
    with np.errstate(divide="ignore", invalid="ignore"):
        terms = np.where(n > d, tail ** 2 * d / (n * (n - d)), 0.0)
    se = float(math.sqrt(terms.sum()))
    z = _z(conf)
    return est, se, est - z * se, est + z * se


# --------------------------------------------------------------------------- tests

def logrank(times_a, events_a, times_b, events_b):
    """Two-sample log-rank test (Mantel-Haenszel; two-sided, 1 degree of freedom).

    At each distinct event time of the pooled sample: O_a = d_a, E_a = d n_a / n,
    V = d (n_a / n) (1 - n_a / n) (n - d) / (n - 1); chi2 = (sum O_a - sum E_a)^2 / sum V.
    Returns (chi2, p); (None, None) when there is no event at all (V = 0).
    logrank_oe() gives the direction.
    """
    chi2, p, _ = _logrank(times_a, events_a, times_b, events_b)
    return chi2, p


def logrank_oe(times_a, events_a, times_b, events_b):
    """Observed minus expected events of sample a in the log-rank test: > 0 means a
    completes sooner than b (more events than expected); None without events."""
    return _logrank(times_a, events_a, times_b, events_b)[2]


def _logrank(times_a, events_a, times_b, events_b):
    ta, ea = _survival_data(times_a, events_a)
    tb, eb = _survival_data(times_b, events_b)
    t = np.concatenate([ta, tb])
    e = np.concatenate([ea, eb])
    in_a = np.concatenate([np.ones(ta.size, bool), np.zeros(tb.size, bool)])
    o_minus_e = 0.0
    var = 0.0
    for u in np.unique(t[e]):
        at_risk = t >= u
        n = np.count_nonzero(at_risk)
        na = np.count_nonzero(at_risk & in_a)
        hit = (t == u) & e
        d = np.count_nonzero(hit)
        da = np.count_nonzero(hit & in_a)
        o_minus_e += da - d * na / n
        if n > 1:
            var += d * (na / n) * (1 - na / n) * (n - d) / (n - 1)
    if var <= 0:
        return None, None, None
    chi2 = o_minus_e ** 2 / var
    return float(chi2), float(_st.chi2.sf(chi2, 1)), float(o_minus_e)


def cox_trend(times, events, covariate):
    """Cox proportional-hazards trend of the completion hazard in a numeric covariate.

    statsmodels PHReg (Breslow ties) with the single covariate. Returns (coef, se, p):
    coef > 0 means a higher covariate completes sooner (time falls with it), coef < 0
    that time grows with it; p is the Wald test of coef = 0. (None, None, None) without
    events, without variation in the covariate, or when the maximum does not exist (the
    fit does not converge: e.g. a monotone likelihood, every completion in the highest
    level).
    """
    from statsmodels.duration.hazard_regression import PHReg

    t, e = _survival_data(times, events)
    x = np.asarray(covariate, dtype=float).reshape(-1)
    if x.size != t.size:
        raise ValueError("covariate and times differ in length")
    if not e.any() or np.ptp(x) == 0:
        return None, None, None
    from statsmodels.tools.sm_exceptions import ConvergenceWarning

    try:
        with warnings.catch_warnings(record=True) as caught, np.errstate(all="ignore"):
            warnings.simplefilter("always")
            res = PHReg(t, x[:, None], status=e.astype(float), ties="breslow").fit(disp=False)
    except np.linalg.LinAlgError:
        return None, None, None
    if any(issubclass(w.category, ConvergenceWarning) for w in caught):
        return None, None, None
    coef, se, p = float(res.params[0]), float(res.bse[0]), float(res.pvalues[0])
    return _none_if_nan(coef), _none_if_nan(se), _none_if_nan(p)


def ols_slope_hac(t, y, maxlags=None, conf=0.95):
    """OLS slope of y on t with a Newey-West (HAC, Bartlett kernel) ``conf`` interval.

    statsmodels OLS, cov_type="HAC" (normal quantiles, with the n/(n-k) small-sample
    factor). maxlags defaults to the Newey-West rule of thumb int(4 (n/100)^(2/9)).
    Returns (slope, lo, hi); lo/hi None with fewer than 3 points.
    """
    import statsmodels.api as sm

    x = np.asarray(t, dtype=float).reshape(-1)
    yy = np.asarray(y, dtype=float).reshape(-1)
    if x.size != yy.size:
        raise ValueError("t and y differ in length")
    if x.size < 2 or np.ptp(x) == 0:
        return None, None, None
    if x.size < 3:
        return float((yy[1] - yy[0]) / (x[1] - x[0])), None, None
    n = x.size
    if maxlags is None:
        maxlags = int(4 * (n / 100.0) ** (2.0 / 9.0))
    res = sm.OLS(yy, sm.add_constant(x)).fit(cov_type="HAC", cov_kwds={"maxlags": int(maxlags), "use_correction": True})
    slope = float(res.params[1])
    lo, hi = res.conf_int(alpha=1 - conf)[1]
    return slope, float(lo), float(hi)


def mean_ci(values, conf=0.95):
    """Mean with a Student-t ``conf`` interval: mean -/+ t_{n-1} s / sqrt(n).

    Returns (mean, lo, hi); lo/hi None for a single value, all None for none.
    """
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size == 0:
        return None, None, None
    m = float(v.mean())
    if v.size < 2:
        return m, None, None
    half = float(_st.t.ppf(0.5 + conf / 2.0, v.size - 1) * v.std(ddof=1) / math.sqrt(v.size))
    return m, m - half, m + half


def bootstrap_ci(fn, groups, n_boot=2000, seed=12, conf=0.95):
    """Percentile bootstrap interval of a statistic of several independent samples.

    @groups is a list of samples, each a list of (time, event) pairs. Each replicate
    resamples every group with replacement independently (same size) and calls
    fn(resampled_groups) with the same structure (a list of lists of (time, event)
    tuples); fn returns a float (or None when undefined for that replicate, which is
    dropped). @seed is an int (or a numpy Generator): the same seed gives the same
    interval. Returns (fn(groups), lo, hi); lo/hi None if no replicate was defined.
    """
    rng = seed if isinstance(seed, np.random.Generator) else np.random.default_rng(seed)
    groups = [list(map(tuple, g)) for g in groups]
    est = fn(groups)
    reps = []
    for _ in range(int(n_boot)):
        sample = []
        for g in groups:
            idx = rng.integers(0, len(g), size=len(g)) if g else np.zeros(0, int)
            sample.append([g[i] for i in idx])
        v = fn(sample)
        if v is not None and np.isfinite(v):
            reps.append(float(v))
    if not reps:
        return _none_if_nan(est), None, None
    a = (1 - conf) / 2
    lo, hi = np.quantile(reps, [a, 1 - a])
    return _none_if_nan(est), float(lo), float(hi)


def brown_forsythe(groups):
    """Brown-Forsythe test of equal spread: scipy's Levene test with center="median".

    @groups: a list of samples; samples with fewer than 2 values are left out. Returns
    (stat, p); (None, None) with fewer than 2 usable samples or no spread at all.
    """
    usable = [np.asarray(g, dtype=float) for g in groups if len(g) >= 2]
    if len(usable) < 2:
        return None, None
    with np.errstate(divide="ignore", invalid="ignore"):
        stat, p = _st.levene(*usable, center="median")
    return _none_if_nan(stat), _none_if_nan(p)


def iqr(values):
    """Interquartile range Q3 - Q1 (numpy's linear interpolation); None when empty."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size == 0:
        return None
    q1, q3 = np.percentile(v, [25, 75])
    return float(q3 - q1)


def coefficient_of_variation(values):
    """Population standard deviation (ddof = 0) over the mean; None when empty or mean 0.

    ddof = 0 because it is used across all UVs of a swarm (the whole population).
    """
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size == 0:
        return None
    m = float(v.mean())
    if m == 0:
        return None
    return float(v.std(ddof=0) / abs(m))
