"""py-pde trackers for segregation runs.

* :class:`BoundsTracker`: stops with a clear reason when a concentration is
  non-finite, leaves [0, 1] beyond a tolerance, or a species' integral drifts;
  it keeps the last good state. Place it first in the tracker list, so that a
  bad state stops the run before any storage tracker writes it.
* :class:`GuardedStorageTracker`: py-pde's storage tracker that skips the
  state a guard (the bounds tracker) has rejected.
* :class:`BandCountTracker`: records band count, dominant wavelength and band
  purity at its interrupts (in memory and in the run file's
  ``/pdeband/bands``), and can stop the run once the band count has not changed
  for a given time (a steady band state) or has reached a target.
* :class:`LiveBandPrinter`: prints the band count to the terminal.
* :class:`LiveKymographTracker`: redraws a kymograph PNG during the run.

Stop reasons are raised as py-pde's ``FinishedSimulation(reason)``, so they end
up in ``eq.diagnostics["controller"]["stop_reason"]``, and each tracker keeps
its own ``stop_reason``.

.. autosummary::
   :nosignatures:

   BoundsTracker
   BandCountTracker
   LiveBandPrinter
   LiveKymographTracker
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
from pde.storage.base import StorageTracker
from pde.trackers.base import FinishedSimulation, TrackerBase

from .bands import dominant_wavelength, find_bands, full_composition
from .errors import ParameterError
from .storage import append_records


def _cell_width(field) -> float:
    return float(field.grid.discretization[0])


class BoundsTracker(TrackerBase):
    """Stop a run whose state is non-finite, out of [0, 1], or not conserved.

    Args:
        interrupts: When to check (py-pde interrupt data).
        tolerance: Allowed excursion below 0 or above 1.
        conservation_tolerance: Allowed relative drift of any species' integral.
    """

    def __init__(self, interrupts=1.0, *, tolerance: float = 1e-8,
                 conservation_tolerance: float = 1e-10):
        super().__init__(interrupts=interrupts)
        if not tolerance >= 0:
            raise ParameterError("bounds.tolerance", tolerance, "a number >= 0")
        if not conservation_tolerance > 0:
            raise ParameterError("bounds.conservation_tolerance", conservation_tolerance,
                                 "a number > 0")
        self.tolerance = tolerance
        self.conservation_tolerance = conservation_tolerance
        self.initial_amounts: np.ndarray | None = None
        self.last_good_state = None
        self.last_good_time: float | None = None
        self.stop_reason: str | None = None
        self.min_concentration = math.inf
        self.max_concentration = -math.inf
        self.conservation_error = 0.0

    def initialize(self, field, info=None) -> float:
        """Record the initial amounts of every species."""
        self.initial_amounts = full_composition(field.data).sum(axis=1)
        self.last_good_state = field.copy()
        self.last_good_time = (info or {}).get("controller", {}).get("t_start", 0.0)
        return super().initialize(field, info)

    def handle(self, field, t: float) -> None:
        """Check the state; raise ``FinishedSimulation`` with the reason if bad."""
        data = np.asarray(field.data)
        if not np.all(np.isfinite(data)):
            bad = np.argwhere(~np.isfinite(data.reshape(-1, data.shape[-1])))[0]
            self._stop(f"non-finite concentration at t = {t:.6g} s (cell {bad[-1]}); "
                       f"last good state at t = {self.last_good_time:.6g} s")
        full = full_composition(data)
        low, high = float(full.min()), float(full.max())
        self.min_concentration = min(self.min_concentration, low)
        self.max_concentration = max(self.max_concentration, high)
        if low < -self.tolerance or high > 1 + self.tolerance:
            self._stop(f"concentration left [0, 1] at t = {t:.6g} s (min {low:.3g}, max "
                       f"{high:.3g}, tolerance {self.tolerance:g})")
        amounts = full.sum(axis=1)
        # relative to each species' amount (to the total for an absent species)
        scale = np.maximum(self.initial_amounts, 1e-12 * self.initial_amounts.sum())
        drift = float(np.max(np.abs(amounts - self.initial_amounts) / scale))
        self.conservation_error = max(self.conservation_error, drift)
        if drift > self.conservation_tolerance:
            self._stop(f"species integral drifted by {drift:.3g} (relative) at t = {t:.6g} s")
        self.last_good_state = field.copy()
        self.last_good_time = t

    def _stop(self, reason: str) -> None:
        self.stop_reason = reason
        raise FinishedSimulation(reason)


class GuardedStorageTracker(StorageTracker):
    """py-pde's storage tracker that writes nothing once a guard has stopped the run.

    py-pde handles every tracker at an interrupt even after one of them asked
    to stop, so a plain storage tracker would still write the bad state. Place
    the :class:`BoundsTracker` guard before this tracker.

    Args:
        storage: The storage.
        interrupts: When to store.
        guard: A tracker with a ``stop_reason`` attribute.
    """

    def __init__(self, storage, interrupts, guard: BoundsTracker):
        super().__init__(storage, interrupts=interrupts)
        self.guard = guard

    def handle(self, field, t: float) -> None:
        """Store the state unless the guard has stopped the run."""
        if self.guard.stop_reason is None:
            super().handle(field, t)


class BandCountTracker(TrackerBase):
    """Record the bands at every interrupt; optionally stop at a steady state.

    Args:
        interrupts: When to count (py-pde interrupt data).
        frictions: Species frictions (for the wavelength of the mean friction).
        min_width: Narrowest band in m (narrower runs merge into neighbours).
        run_file: If given, each record is appended to ``/pdeband/bands`` there.
        steady_time: Stop when the count has not changed for this long (s).
        target_count: Stop when the count reaches this number.
        threshold: Band threshold (see :func:`pdeband.bands.find_bands`).
        guard: Optional :class:`BoundsTracker`; nothing is recorded once it has
            stopped the run.
    """

    def __init__(
        self,
        interrupts=1.0,
        *,
        guard: BoundsTracker | None = None,
        frictions: tuple[float, ...] | None = None,
        min_width: float = 0.0,
        run_file: str | Path | None = None,
        steady_time: float | None = None,
        target_count: int | None = None,
        threshold: float | None = None,
    ):
        super().__init__(interrupts=interrupts)
        if steady_time is not None and not steady_time > 0:
            raise ParameterError("bands.steady_time", steady_time, "a time > 0 in s")
        if target_count is not None and not (isinstance(target_count, int) and target_count > 0):
            raise ParameterError("bands.target_count", target_count, "a positive integer")
        self.frictions = frictions
        self.min_width = min_width
        self.run_file = Path(run_file) if run_file else None
        self.steady_time = steady_time
        self.target_count = target_count
        self.threshold = threshold
        self.guard = guard
        self.times: list[float] = []
        self.counts: list[int] = []
        self.wavelengths: list[float] = []
        self.purities: list[float] = []
        self.stop_reason: str | None = None
        self._changed_at: float | None = None

    def handle(self, field, t: float) -> None:
        """Count the bands of the current state."""
        if self.guard is not None and self.guard.stop_reason is not None:
            return
        dz = _cell_width(field)
        bands = find_bands(field.data, dz, threshold=self.threshold, min_width=self.min_width)
        count = len(bands)
        widths = np.array([b.width for b in bands])
        purity = float(np.dot(widths, [b.purity for b in bands]) / widths.sum())
        wavelength = dominant_wavelength(field.data, dz, self.frictions)
        if not self.counts or count != self.counts[-1]:
            self._changed_at = t
        self.times.append(float(t))
        self.counts.append(count)
        self.wavelengths.append(float(wavelength))
        self.purities.append(purity)
        if self.run_file is not None:
            append_records(self.run_file, "bands", {
                "times": t, "count": count, "wavelength": wavelength, "purity": purity,
            })
        if self.target_count is not None and count == self.target_count:
            self._stop(f"band count reached the target {count} at t = {t:.6g} s")
        if (self.steady_time is not None and count > 1 and self._changed_at is not None
                and t - self._changed_at >= self.steady_time):
            self._stop(f"steady band state: {count} bands unchanged for "
                       f"{t - self._changed_at:.6g} s (since t = {self._changed_at:.6g} s)")

    def _stop(self, reason: str) -> None:
        self.stop_reason = reason
        raise FinishedSimulation(reason)

    @property
    def history(self) -> list[list[float]]:
        """list: ``[t, count]`` pairs."""
        return [[t, n] for t, n in zip(self.times, self.counts, strict=True)]


class LiveBandPrinter(TrackerBase):
    """Print ``t, band count, wavelength`` lines while the run goes on.

    Args:
        interrupts: When to print.
        stream: Where to print (default stderr, beside the progress bar).
        min_width: Narrowest band in m.
    """

    def __init__(self, interrupts=1.0, *, stream=None, min_width: float = 0.0):
        super().__init__(interrupts=interrupts)
        self.stream = stream
        self.min_width = min_width

    def handle(self, field, t: float) -> None:
        """Print the current band count."""
        dz = _cell_width(field)
        count = len(find_bands(field.data, dz, min_width=self.min_width))
        wavelength = dominant_wavelength(field.data, dz)
        stream = self.stream or sys.stderr
        print(f"t = {t:12.6g} s   bands {count:4d}   wavelength {wavelength * 100:7.3g} cm",
              file=stream, flush=True)


class LiveKymographTracker(TrackerBase):
    """Redraw a kymograph (z against t, dominant species) into a PNG file.

    Args:
        path: The PNG file, rewritten at every interrupt.
        interrupts: When to redraw.
    """

    def __init__(self, path: str | Path, interrupts=1.0):
        super().__init__(interrupts=interrupts)
        self.path = Path(path)
        self.times: list[float] = []
        self.frames: list[np.ndarray] = []

    def handle(self, field, t: float) -> None:
        """Add the current state and redraw."""
        from matplotlib.figure import Figure

        full = full_composition(field.data)
        self.times.append(float(t))
        self.frames.append(np.argmax(full, axis=0))
        if len(self.frames) < 2:
            return
        figure = Figure(figsize=(6, 4), layout="constrained")
        ax = figure.subplots()
        length = field.grid.axes_bounds[0][1]
        ax.imshow(np.array(self.frames), aspect="auto", origin="lower", interpolation="nearest",
                  extent=(0, length * 100, self.times[0], self.times[-1]), cmap="viridis")
        ax.set_xlabel("z [cm]")
        ax.set_ylabel("t [s]")
        ax.set_title(f"dominant species, t = {t:.4g} s")
        temporary = self.path.with_suffix(".tmp.png")
        figure.savefig(temporary, dpi=80)
        temporary.replace(self.path)
