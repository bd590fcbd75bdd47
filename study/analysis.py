"""Signal metrics for the paper study (numpy only): peaks, RMS, spectra, local-vibration fits."""

import numpy as np


def peak(x):
    x = np.asarray(x, dtype=float)
    return float(np.max(np.abs(x))) if x.size else float("nan")


def rms(x):
    x = np.asarray(x, dtype=float)
    return float(np.sqrt(np.mean(x * x))) if x.size else float("nan")


def pct(a, b):
    """Difference of a relative to b in percent: 100 (a - b) / |b|."""
    if not np.isfinite(a) or not np.isfinite(b) or b == 0:
        return float("nan")
    return 100.0 * (a - b) / abs(b)


def window(t, t0, t1):
    return (t >= t0) & (t <= t1)


def spectrum(t, y, pad=1 << 16):
    """One-sided amplitude spectrum of y(t) (uniform t) with a Hann window, zero padded.
    Amplitudes are scaled so a sinusoid of amplitude A gives a peak of about A."""
    y = np.asarray(y, dtype=float)
    n = y.size
    dt = float(t[1] - t[0])
    w = np.hanning(n)
    y = (y - y.mean()) * w
    nfft = max(pad, 1 << int(np.ceil(np.log2(n))))
    Y = np.fft.rfft(y, nfft)
    f = np.fft.rfftfreq(nfft, dt)
    amp = 2.0 * np.abs(Y) / w.sum()
    return f, amp


def line_amplitude(t, y, f0, rel_band=0.08):
    """Largest spectral amplitude of y within f0 (1 +- rel_band)."""
    f, amp = spectrum(t, y)
    sel = (f >= f0 * (1 - rel_band)) & (f <= f0 * (1 + rel_band))
    return float(amp[sel].max()) if sel.any() else float("nan")


def jerk_rms(t, a):
    """RMS of da/dt: a roughness measure (smaller = smoother)."""
    if len(a) < 3:
        return float("nan")
    return rms(np.diff(a) / np.diff(t))


def _moving_average(y, n):
    n = max(1, int(n))
    if n == 1:
        return y.copy()
    k = np.ones(n) / n
    pad = n // 2
    yp = np.concatenate([np.full(pad, y[0]), y, np.full(n - 1 - pad, y[-1])])
    return np.convolve(yp, k, mode="valid")


def lowpass(t, y, fc):
    """Brick-wall FFT low-pass at fc (Hz) of a uniformly sampled signal (mean and trend kept)."""
    y = np.asarray(y, dtype=float)
    n = y.size
    if n < 4:
        return y.copy()
    dt = float(t[1] - t[0])
    x = np.arange(n)
    lin = y[0] + (y[-1] - y[0]) * x / (n - 1)
    Y = np.fft.rfft(y - lin)
    f = np.fft.rfftfreq(n, dt)
    Y[f > fc] = 0.0
    return np.fft.irfft(Y, n) + lin


def fit_damped(t, y, f_guess, sig_max=400.0):
    """Least-squares fit y ~ exp(-s t) (A cos 2pi f t + B sin 2pi f t) + C + D t over a grid of
    (f, s), the linear coefficients solved exactly. Returns f, s, amplitude at t[0], rms residual."""
    tt = np.asarray(t, float) - t[0]
    y = np.asarray(y, float)
    base = np.column_stack([np.ones_like(tt), tt])

    def search(freqs, decays, best):
        """Least-squares fit of a e^(-sigma t) cos(2 pi f t + phase) + linear trend on a grid."""
        for f in freqs:
            c, s_ = np.cos(2 * np.pi * f * tt), np.sin(2 * np.pi * f * tt)
            for sg in decays:
                e = np.exp(-sg * tt)
                X = np.column_stack([e * c, e * s_, base])
                coef, res, *_ = np.linalg.lstsq(X, y, rcond=None)
                r = float(res[0]) if res.size else float(np.sum((X @ coef - y) ** 2))
                if r < best[0]:
                    best = (r, f, sg, float(np.hypot(coef[0], coef[1])))
        return best

    fs = f_guess * np.linspace(0.6, 1.5, 46)
    ss = np.linspace(0.0, sig_max, 81)
    best = search(fs, ss, (np.inf, f_guess, 0.0, 0.0))
    # refine around the best grid point
    _, f0, s0, _ = best
    df, ds = fs[1] - fs[0], ss[1] - ss[0]
    best = search(np.linspace(f0 - df, f0 + df, 11), np.linspace(max(0.0, s0 - ds), s0 + ds, 11), best)
    r, f, sg, a = best
    return f, sg, a, float(np.sqrt(r / max(1, y.size)))


def local_vibration(t, y, fmin=6.0, threshold=0.01):
    """Dominant frequency and exponential decay of a transient y(t) (e.g. the contact compression
    P/kH = V - W of a wheelset, in mm, after it enters or leaves the section).

    1. f_fft: the largest peak above fmin of the Hann-windowed, detrended spectrum;
    2. from the largest extremum of the detrended signal to the end of the window, a least-squares
       fit of a damped sinusoid plus a linear trend gives f (Hz), the decay rate sigma (1/s) and the
       amplitude a0 at the fit start; delta = sigma/f is the logarithmic decrement per cycle;
    3. t_settle: time from the window start until the fitted envelope a0 exp(-sigma t) falls below
       `threshold` (same unit as y); inf if it never does.
    Returns a dict; NaN where the window is too short."""
    nan = float("nan")
    out = {"f_fft": nan, "f": nan, "sigma": nan, "delta": nan, "amp0": nan, "t_settle": nan,
           "resid": nan}
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 32:
        return out
    y = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    f, amp = spectrum(t, y)
    sel = f >= fmin
    if not sel.any():
        return out
    f0 = float(f[sel][np.argmax(amp[sel])])
    out["f_fft"] = f0
    k0 = int(np.argmax(np.abs(y)))
    if t.size - k0 < max(16, int(2.0 / (f0 * (t[1] - t[0])))):
        k0 = 0
    ff, sg, a0, res = fit_damped(t[k0:], y[k0:], f0)
    out.update(f=ff, sigma=sg, delta=sg / ff, amp0=a0, resid=res)
    if a0 <= threshold:
        out["t_settle"] = float(t[k0] - t[0])
    elif sg > 0:
        out["t_settle"] = float(t[k0] - t[0] + np.log(a0 / threshold) / sg)
    else:
        out["t_settle"] = float("inf")
    return out


def xcorr_lag(t, a, b, max_lag):
    """Lag (s) that maximises the normalised cross-correlation of a(t) against b(t):
    positive means a lags behind b."""
    a = np.asarray(a, float) - np.mean(a)
    b = np.asarray(b, float) - np.mean(b)
    dt = float(t[1] - t[0])
    m = int(max_lag / dt)
    best, best_lag = -np.inf, 0
    n = a.size
    for k in range(-m, m + 1):
        if k >= 0:
            x, y = a[k:], b[:n - k]
        else:
            x, y = a[:n + k], b[-k:]
        if x.size < 10:
            continue
        den = np.sqrt(np.dot(x, x) * np.dot(y, y))
        c = np.dot(x, y) / den if den > 0 else 0.0
        if c > best:
            best, best_lag = c, k
    return best_lag * dt, float(best)


def dominant_frequency(t, y, fmin=0.2, fmax=None):
    f, amp = spectrum(t, y)
    sel = f >= fmin
    if fmax is not None:
        sel &= f <= fmax
    return float(f[sel][np.argmax(amp[sel])]) if sel.any() else float("nan")
