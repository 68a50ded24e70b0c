"""analyze(run) -> Analysis: regime, pitch, transient length and partial slips of one run, with
the measured figures behind them (docs/analysis.md)."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from . import pitch, slips
from .periods import periodicity
from .record import Record
from .regimes import Criteria, classify
from .transients import transient_length
from .waveform import amplitude_trend, fold, folded_sawtooth_similarity

LOWPASS_MARGIN = 2.0          # nominal periods of run before the window fed to the low-pass filter
SETTLE_PERIODS = 2            # nominal periods at the start of a run left out of its decay trend


@dataclass(frozen=True)
class Analysis:
    """The analysis of the final ``window_periods`` periods of a run (``window_start_s`` to
    ``window_end_s``), and of the whole run for the transient. Frequencies in Hz, times in s,
    pitch in cents (positive = flat of ``f0_hz``). ``frequency_hz`` is None unless the motion is
    periodic (Helmholtz: from the flybacks; double slip and higher types: from the
    autocorrelation, ``pitch_method``). ``transient_periods`` and ``transient_established`` are
    None unless the run started from rest and is read whole (a run too large to load,
    run.LOAD_LIMIT, is analysed over its final record.SPAN_S seconds). ``partial_slips_per_point`` has one entry per contact
    point of the run (0 = bridge-side edge).

    The figures behind the regime (docs/analysis.md): ``periodicity`` (peak autocorrelation near
    1/f0) at lag ``period_s``; ``sawtooth`` (similarity of the folded bridge force to a sawtooth);
    ``flyback`` (the folded bridge force's range over Helmholtz's flyback 2 Z0 v_b / beta,
    bow-centre beta; None for a still bow);
    ``amplitude_trend_db_per_period`` (over the window); ``decay_db_per_period`` (the amplitude
    trend over the final ``decay_window_s``, the fundamental's decay time tau1 = Q1 / (pi f0) when
    the run is that long, else the run after its first two periods), ``free_decay_db_per_period``
    (the free fundamental's, 8.686 pi / Q1), ``decay_ratio`` (the fall as a fraction of the free
    one; None unless the run covers tau1: ``decay_resolved``); ``stick_fraction`` (force-weighted
    time the contact sticks; Helmholtz: 1 - beta); ``held_fraction`` (time in which some point
    moves with the bow, the bow holding the string); ``main_slip_fraction`` (time in main slips
    in which the bow holds no point, the string slipping by its motion; Helmholtz: about beta);
    ``min_slip_spacing`` (shortest interval between main slips, periods; None below two)."""

    regime: str
    slips_per_period: float
    frequency_hz: float | None
    flattening_cents: float | None
    pitch_method: str | None
    transient_periods: int | None
    transient_established: bool | None
    partial_slips_per_period: float
    partial_slip_points: tuple
    partial_slips_per_point: tuple
    periodicity: float
    period_s: float
    sawtooth: float
    flyback: float | None
    amplitude_trend_db_per_period: float
    decay_db_per_period: float
    free_decay_db_per_period: float
    decay_ratio: float | None
    decay_resolved: bool
    decay_window_s: float
    stick_fraction: float
    held_fraction: float
    main_slip_fraction: float
    min_slip_spacing: float | None
    beta: float
    f0_hz: float
    window_start_s: float
    window_end_s: float
    window_periods: int
    criteria: dict

    def to_dict(self) -> dict:
        """Every field as plain JSON-safe Python values (tuples become lists)."""
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    def summary(self) -> dict:
        """The key figures for ``simulate --json``: transient_periods only for a start from rest."""
        keys = ["regime", "slips_per_period", "frequency_hz", "flattening_cents", "partial_slips_per_period"]
        if self.transient_periods is not None:
            keys.insert(4, "transient_periods")
        return {k: getattr(self, k) for k in keys}


def analyze(run, criteria: Criteria | None = None, **options) -> Analysis:
    """Analyse the final periods of a run: regime, pitch, transient and partial slips.

    Parameters
    ----------
    run : Run
        A run recorded with record='all' (decimate allowed); one whose arrays exceed
        run.LOAD_LIMIT (256 MB) is analysed over its final record.SPAN_S (1 s).
    criteria : Criteria, optional
        Thresholds (regimes.Criteria, docs/analysis.md); by default Criteria with ``options``.
    **options
        Fields of Criteria to replace, e.g. ``periods=20`` (periods analysed).

    Returns
    -------
    Analysis
        Regime, frequency [Hz], flattening [cents], transient [periods] and the figures behind them.

    Raises
    ------
    ParameterError
        Something that is not a run, a run without the stick/slip record, or one shorter than
        ``periods`` (1 + ``lag_search``) nominal periods.

    Examples
    --------
    >>> from bowedstring import simulate
    >>> a = analyze(simulate(duration=0.2))
    >>> a.regime, round(a.flattening_cents)
    ('helmholtz', -6)
    """
    c = criteria if criteria is not None else Criteria.with_options(**options)
    nominal = c.periods * (1 + c.lag_search)
    rec = Record.from_run(run, nominal)
    fs, t0 = rec.sample_rate, 1.0 / rec.f0
    n = rec.bridge_force.size
    force = rec.bridge_force if rec.bow_velocity[-1] >= 0 else -rec.bridge_force     # flybacks fall when bowing in +x

    # periodicity over the longest window, on the low-passed force
    n_long = min(n, int(np.ceil(nominal * t0 * fs)))
    margin = min(n - n_long, int(LOWPASS_MARGIN * t0 * fs))
    smooth = pitch.lowpass(force[n - n_long - margin:], fs, rec.f0)[margin:]
    r, lag = periodicity(smooth, fs, t0, c.lag_search)
    periodic = r >= c.min_periodicity
    period = lag if periodic else t0

    # the window: the final c.periods periods
    n_win = min(n, round(c.periods * period * fs))
    lo = -(-(n - n_win) // rec.every)                       # first per-point record in the window
    on, main_slips, figures = _slips(rec, c, lo, period)
    folded = fold(force[-n_win:], fs, period)                # the sawtooth's and the flyback's
    sawtooth = folded_sawtooth_similarity(folded)
    trend = amplitude_trend(force[-n_win:], rec.bow_velocity[-n_win:], fs, period)
    decay = _decay(rec, force, period)
    flyback = _flyback(rec, folded, n_win)
    edges = None if flyback is None else (flyback * (1 + rec.half_width / rec.beta), flyback * (1 - rec.half_width / rec.beta))
    near = rec.beta - rec.half_width                         # the whole contact slips for the near edge's slip
    regime = classify(c, held_ratio=figures["held_fraction"] / (1 - rec.beta), main_slips=main_slips,
                      periodicity=r, trend_db=trend, decay_ratio=decay["decay_ratio"],
                      slips_per_period=figures["slips_per_period"], slip_spacing=figures["min_slip_spacing"],
                      sawtooth=sawtooth, flyback=edges, slip_time=figures["main_slip_fraction"] / near, beta=near)

    frequency, method = None, None
    if regime == "helmholtz":
        tail = smooth[-n_win:]
        frequency, method = pitch.frequency_from_crossings(pitch.falling_crossings(tail - tail.mean(), fs)), "flyback"
        if frequency is not None and abs(frequency * period - 1) > c.period_tolerance:
            frequency = None            # extra or missed crossings (ripples, spikes): the period itself is better
    if frequency is None and periodic and regime != "decaying":
        frequency, method = 1.0 / period, "autocorrelation"

    transient, established = None, None
    if rec.start == "rest" and rec.offset == 0:      # a run read in part has lost its transient
        transient, established = transient_length(on * rec.record_step, period, c.period_tolerance,
                                                  c.max_transient_periods, regime == "helmholtz")
    return Analysis(
        regime=regime, frequency_hz=frequency, pitch_method=method,
        flattening_cents=None if frequency is None else pitch.flattening_cents(frequency, rec.f0),
        transient_periods=transient, transient_established=established, periodicity=r, period_s=lag,
        sawtooth=sawtooth, flyback=flyback, amplitude_trend_db_per_period=trend, beta=rec.beta, f0_hz=rec.f0,
        window_start_s=(rec.offset + n - n_win) / fs, window_end_s=(rec.offset + n) / fs, window_periods=c.periods, criteria=c.as_dict(),
        **decay, **figures)


def resolved_duration(q1: float, f0: float, decay_times: float = 1.0) -> float:
    """A run length [s] whose decay trend the analysis resolves: ``decay_times`` (at least 1) times
    the fundamental's decay time tau1 = ``q1`` / (pi ``f0``), plus the SETTLE_PERIODS left out at
    the start, rounded up to 0.1 s."""
    return float(np.ceil(10 * (max(1.0, decay_times) * q1 / (np.pi * f0) + SETTLE_PERIODS / f0)) / 10)


def _flyback(rec: Record, folded: np.ndarray, n_samples: int) -> float | None:
    """The range of the bridge force's last ``n_samples`` folded over the window's mean period
    (``folded``: a stray spike averages out) over Helmholtz's flyback 2 Z0 v_b / beta (Euphonics
    9.2), v_b the mean bow speed over the same samples; None when the bow is still."""
    speed = float(np.mean(np.abs(rec.bow_velocity[-n_samples:])))
    if speed == 0.0 or rec.impedance == 0.0:
        return None
    return float(np.ptp(folded) * rec.beta / (2.0 * rec.impedance * speed))


def _decay(rec: Record, force: np.ndarray, period: float) -> dict:
    """The amplitude trend over the final decay time tau1 of the fundamental (or the run after its
    first SETTLE_PERIODS periods, if shorter), against the free fundamental's fall 8.686 pi / Q1
    [dB per period]. Only a span of tau1 resolves a fall slower than the free string's from the
    fluctuations of a steady motion; the ratio is None below it."""
    fs, n = rec.sample_rate, force.size
    span = min(rec.decay_time, n / fs - SETTLE_PERIODS / rec.f0)
    m = round(span * fs)
    slope = amplitude_trend(force[-m:], rec.bow_velocity[-m:], fs, period)
    free = 20 * np.log10(np.e) * np.pi / rec.q1
    resolved = span >= rec.decay_time
    return {"decay_db_per_period": slope, "free_decay_db_per_period": free,
            "decay_ratio": -slope / free if resolved else None, "decay_resolved": resolved, "decay_window_s": m / fs}


def _slips(rec: Record, c: Criteria, lo: int, period: float) -> tuple[np.ndarray, int, dict]:
    """(main-slip onsets [record index], main slips in the window, Analysis fields) of the
    stick/slip record from index ``lo``.
    Slips are found from one nominal period before the window (from the start of a run from rest,
    whose transient needs them all), so that a slip running into the window is seen whole."""
    near = max(0, lo - int(np.ceil(1.0 / rec.f0 / rec.record_step)))
    first = 0 if rec.start == "rest" else near
    recent = rec.since(near)
    on, off, _ = slips.main_slips(recent if first == near else rec.since(first), c.min_stick, c.min_slip_share)
    on, off = on + first, off + first
    in_window = on[on >= lo]
    gaps = np.diff(in_window) * rec.record_step / period
    width = int(round(c.partial_resolution / rec.f0 / rec.record_step))
    events, per_point = slips.partial_slip_onsets(recent, np.maximum(on - near, 0), np.maximum(off - near, 0), width)
    per_period = np.zeros(rec.n_points)
    per_period[rec.points] = [np.count_nonzero(a >= lo - near) for a in per_point]
    per_period /= c.periods
    return on, in_window.size, {
        "slips_per_period": in_window.size / c.periods,
        "min_slip_spacing": float(gaps.min()) if gaps.size else None,
        "partial_slips_per_period": np.count_nonzero(events >= lo - near) / c.periods,
        "partial_slip_points": tuple(int(p) for p in np.flatnonzero(per_period > 0)),
        "partial_slips_per_point": tuple(float(v) for v in per_period),
        "stick_fraction": slips.stick_fraction(rec, lo),
        "held_fraction": slips.held_fraction(rec, lo, c.held_tolerance),
        "main_slip_fraction": slips.slip_fraction(rec, on, off, lo, c.held_tolerance)}
