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


def local_vibration(t, y, fmin=6.0):
    """Dominant frequency and exponential decay of a transient y(t) (e.g. the contact compression
    P/kH of a wheelset after it enters or leaves the section).

    1. dominant frequency f_fft: the largest peak above fmin of the Hann-windowed spectrum;
    2. high-pass: y minus its moving average over one period 1/f_fft (removes slow bogie motion);
    3. f_zc from the mean spacing of the zero crossings of the high-passed signal;
    4. decay rate sigma (1/s) from a least-squares fit of ln|extremum| vs time, from the largest
       extremum on while the extrema stay above 2 % of it; log decrement delta = sigma / f_zc.
    Returns a dict; NaN where the window is too short."""
    out = {"f_fft": float("nan"), "f_zc": float("nan"), "sigma": float("nan"),
           "delta": float("nan"), "amp0": float("nan"), "n_ext": 0}
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    if t.size < 16:
        return out
    dt = float(t[1] - t[0])
    y = y - np.polyval(np.polyfit(t - t[0], y, 1), t - t[0])
    f, amp = spectrum(t, y)
    sel = f >= fmin
    if not sel.any():
        return out
    f0 = float(f[sel][np.argmax(amp[sel])])
    out["f_fft"] = f0
    yh = y - _moving_average(y, round(1.0 / (f0 * dt)))
    # zero crossings (linear interpolation)
    s = np.signbit(yh)
    idx = np.nonzero(s[1:] != s[:-1])[0]
    if idx.size >= 3:
        tz = t[idx] - yh[idx] * dt / (yh[idx + 1] - yh[idx])
        out["f_zc"] = float(1.0 / (2.0 * np.mean(np.diff(tz))))
    # extrema between consecutive zero crossings
    ext_t, ext_a = [], []
    for i0, i1 in zip(idx[:-1], idx[1:]):
        seg = np.abs(yh[i0 + 1:i1 + 1])
        if seg.size:
            k = int(np.argmax(seg))
            ext_t.append(t[i0 + 1 + k])
            ext_a.append(seg[k])
    ext_t, ext_a = np.array(ext_t), np.array(ext_a)
    if ext_a.size >= 3:
        k0 = int(np.argmax(ext_a))
        et, ea = ext_t[k0:], ext_a[k0:]
        keep = ea >= 0.02 * ea[0]
        # stop at the first extremum below the threshold
        stop = np.argmin(keep) if not keep.all() else keep.size
        et, ea = et[:stop], ea[:stop]
        out["amp0"] = float(ea[0])
        out["n_ext"] = int(ea.size)
        if ea.size >= 3:
            slope = np.polyfit(et - et[0], np.log(ea), 1)[0]
            out["sigma"] = float(-slope)
            fz = out["f_zc"] if np.isfinite(out["f_zc"]) else f0
            out["delta"] = float(-slope / fz)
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
