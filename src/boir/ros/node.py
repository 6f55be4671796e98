"""The logic of boir's ROS nodes, with no ROS in it: plain data in, plain data out.

Both nodes (:mod:`boir.ros.ros1`, :mod:`boir.ros.ros2`) turn their messages into the small
records below, call :class:`NodeCore` and turn what it returns back into messages. Everything a
node decides is decided here, so it is tested here, without a ROS installation:

* **Maps** (:class:`MapIn`, an ``OccupancyGrid`` as a flat array plus metadata) are handed to a
  worker thread that computes the path-length fields of every goal; a callback never waits for
  that. When the fields are ready they replace the old ones under a lock, so an update uses
  either the old map's fields or the new map's, never a mix. A map that cannot be used (wrong
  frame, a goal in an obstacle, malformed data) is logged and the old one stays.
  With the default observer the fields are solved in a child process, which :meth:`NodeCore.close`
  stops at once, so a node can exit promptly at any moment.
* **Poses** (:class:`PoseIn`) arriving before the first map is ready get no belief (one log
  line). Otherwise each pose (or, with ``rate_hz``, each :meth:`NodeCore.tick`) advances the
  filter and returns a :class:`BeliefOut`: the belief with the goal names, the most probable
  goal, and marker descriptions (:class:`MarkerOut`) sized and coloured by probability.
* **Clicks** (:class:`ClickIn`, a map point) select the nearest goal within ``click_radius_m``
  and take effect at the next update, whatever their stamp.
* **Time**: messages are taken in the order they arrive; header stamps only measure durations
  (AIRM's window). A stamp a little older than the last one (AMCL stamps poses with the laser
  scan's time, RViz stamps clicks with "now") is taken as the last time. A jump back of more
  than ``time_jump_tolerance_s`` (1 s), or ``/clock`` going back (:meth:`NodeCore.on_clock`),
  is a genuine reset (a bag loop, a simulation restart): the belief is reset once, logged.
* **Goal sets** (:meth:`NodeCore.on_goals`, a goal-file YAML document as the ``~goals`` topic
  carries it) replace the goals at run time, by name: goals that stay keep their belief, new ones
  enter with 1/N, missing ones leave (their mass renormalised over the rest). The new goals'
  fields are solved on the worker thread; until they are ready the node keeps updating over the
  old goal set.
* **Frames**: poses and clicks in another frame are transformed into the map frame with a
  :data:`TransformLookup` (tf in the nodes) when one is given and knows the transform; else they
  are dropped with a warning.
* Malformed or wrong-frame messages are logged and dropped; no callback raises.

Examples
--------
>>> import numpy as np
>>> from boir.trial import Goal, StepObservation
>>> def straight(grid, goals):
...     def observe(x, y, yaw):
...         d = np.array([np.hypot(g.x - x, g.y - y) for g in goals])
...         b = np.degrees([np.arctan2(g.y - y, g.x - x) - yaw for g in goals])
...         a = np.abs((b + 180.0) % 360.0 - 180.0)
...         return StepObservation(angle_deg=a, path_m=d, euclid_m=d)
...     return observe
>>> config = NodeConfig(goals=(Goal("a", 4.5, 0.5), Goal("b", 0.5, 4.5)), method="BOIR")
>>> core = NodeCore(config, observer_factory=straight, synchronous=True)
>>> core.on_map(MapIn(data=[0] * 25, width=5, height=5, resolution_m=1.0))
>>> out = core.on_pose(PoseIn(t_s=0.0, x_m=0.5, y_m=0.5, yaw_rad=0.0))
>>> out.most_probable
'a'
>>> core.close()
"""

from __future__ import annotations

import math
import shutil
import tempfile
import threading
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np

from boir.errors import BoirError, MapError
from boir.filters.recognizers import min_goals_of
from boir.geometry.grid import OccupancyGrid
from boir.helper import HelperGoneError, HelperProcess
from boir.ros.config import NodeConfig
from boir.ros.markers import goal_markers
from boir.ros.messages import (
    norm_frame,
    transform_pose_2d,
)
from boir.ros.records import (
    BeliefOut,
    ClickIn,
    LogSink,
    MapIn,
    ObserverFactory,
    PoseIn,
    PythonLog,
    TransformLookup,
)
from boir.stream import Observe
from boir.trial import Goal

# Wrong-frame messages at 10-50 Hz would flood the log: say it once per frame, then every this
# many drops.
_DROP_LOG_EVERY = 100


class _CancelledError(Exception):
    """The core was closed while a map was being processed."""


class NodeCore:
    """The node's state and decisions, thread-safe, with no ROS dependency.

    Parameters
    ----------
    config : NodeConfig
    observer_factory : callable, optional
        ``(grid, goals) -> observe``, run on the worker thread. Default: the path-length fields
        of :mod:`boir.geometry.fields`, solved in a child process (the solve takes tens of seconds
        and most of the memory on a large map; the child is stopped at once by :meth:`close`, and
        the node process only loads the solved fields).
    log : LogSink, optional
        Where to log (rospy/rclpy adapters in the nodes; Python logging by default).
    synchronous : bool
        Process maps in the calling thread (tests and doctests); a node leaves it False.
    transform : TransformLookup, optional
        Frame lookup (tf) for poses and clicks not in the map frame; without it they are dropped.

    Notes
    -----
    All public methods may be called from any thread. None of them raises on bad messages;
    they log and return None.
    """

    def __init__(
        self,
        config: NodeConfig,
        *,
        observer_factory: ObserverFactory | None = None,
        log: LogSink | None = None,
        synchronous: bool = False,
        transform: TransformLookup | None = None,
    ) -> None:
        self.config = config
        self.log: LogSink = log or PythonLog()
        self._factory = observer_factory
        self.transform = transform
        self._map_frame = norm_frame(config.map_frame)
        self._lock = threading.RLock()  # guards the recogniser, the observer and the clock
        self._observer: Observe | None = None
        self._map_generation = 0  # maps received
        self._ready_generation = 0  # generation of the fields in use
        self.stream = config.make_stream(self._observe)
        self._latest_pose: PoseIn | None = None
        self._dropped = 0  # poses that got no belief because no map was ready
        self._frame_drops: dict[tuple[str, str], int] = {}
        self._last_t: float | None = None  # time of the last update (arrival order)
        self._clock_t: float | None = None  # last /clock time
        self._synchronous = synchronous
        self._pending: tuple[int, MapIn] | None = None
        self._goals: tuple[Goal, ...] = tuple(config.goals)  # the goal set in the stream's order
        self._grid: OccupancyGrid | None = None  # the map of the fields in use
        self._pending_goals: tuple[tuple[Goal, ...], float | None, str] | None = None
        self._wake = threading.Condition()
        self._closed = False
        self._helper: HelperProcess | None = None  # the field solver's process, while one runs
        self._cache_dir: str | None = None
        self._map_ready = threading.Event()
        self._worker: threading.Thread | None = None
        if not synchronous:
            self._worker = threading.Thread(target=self._work, name="boir-fields", daemon=True)
            self._worker.start()

    # -- map -------------------------------------------------------------------------------
    @property
    def map_ready(self) -> bool:
        """Whether fields of some map are in use."""
        return self._map_ready.is_set()

    def wait_for_map(self, timeout_s: float | None = None) -> bool:
        """Block until the first map's fields are ready (not for callbacks); True if ready."""
        return self._map_ready.wait(timeout_s)

    def on_map(self, msg: MapIn) -> None:
        """Accept a map; its fields are computed on the worker thread (never here)."""
        if norm_frame(msg.frame_id) not in (self._map_frame, ""):
            self.log.warning(
                f"map in frame {msg.frame_id!r}, not the map frame {self._map_frame!r}: dropped"
            )
            return
        with self._wake:
            if self._closed:
                return
            self._map_generation += 1
            # Only the newest waiting map matters: an older one would be replaced at once.
            self._pending = (self._map_generation, msg)
            self._wake.notify()
        if self._synchronous:
            self._process_pending()

    def set_grid(self, grid: OccupancyGrid) -> None:
        """Use a ready grid (e.g. from a map file), through the same path as a map message."""
        self.on_map(
            MapIn(
                data=grid.occupancy.ravel(),
                width=grid.cols,
                height=grid.rows,
                resolution_m=grid.resolution_m,
                origin_x_m=grid.origin_x_m,
                origin_y_m=grid.origin_y_m,
                frame_id=self._map_frame,
            )
        )

    def _work(self) -> None:
        while True:
            with self._wake:
                while self._pending is None and self._pending_goals is None and not self._closed:
                    self._wake.wait()
                if self._closed:
                    return
            self._process_pending()
            self._process_goals()

    def _solve(self, grid: OccupancyGrid, goals: Sequence[Goal] | None = None) -> Observe:
        """The observer of a grid (for ``goals``, the goal set in use by default): the factory
        here, or the fields from a helper process (:mod:`boir.ros.fieldsolver`)."""
        if goals is None:
            with self._lock:
                goals = self._goals
        if self._factory is not None:
            return self._factory(grid, goals)
        from boir.ros import fieldsolver

        with self._wake:
            if self._cache_dir is None:
                self._cache_dir = tempfile.mkdtemp(prefix="boir-fields-")
            cache = self._cache_dir
        # Each map gets its own folder, so a replaced map's fields never linger.
        folder = Path(tempfile.mkdtemp(dir=cache))
        job = (grid, tuple(goals), self.config.costmap, self.config.metric)
        try:
            with self._wake:
                if self._closed:
                    raise _CancelledError
                # Started by this thread, so it dies with it (and with the node).
                helper = self._helper = HelperProcess()
            self.log.info(f"path-length fields being solved by process {helper.pid}")
            try:
                # Its warnings (goals snapped) are given again here, by build_observer.
                helper.call(fieldsolver.solve_into, *job, folder)
            except HelperGoneError as err:
                if self._closed:
                    self.log.info(f"field solver process {helper.pid} stopped before it finished")
                    raise _CancelledError from None
                raise MapError(f"the field solver process stopped: {err}") from err
            except Exception as err:  # the solver's error, named as before
                raise MapError(f"{type(err).__name__}: {err}") from err
            finally:
                with self._wake:
                    self._helper = None
                helper.close()
            if self._closed:
                raise _CancelledError
            # Solved: loading the cached fields costs a fraction of solving them.
            return fieldsolver.build_observer(*job, folder)
        finally:
            shutil.rmtree(folder, ignore_errors=True)

    def _process_pending(self) -> None:
        with self._wake:
            job, self._pending = self._pending, None
        if job is None:
            return
        generation, msg = job
        try:
            grid = OccupancyGrid.from_flat(
                np.asarray(msg.data),
                int(msg.width),
                int(msg.height),
                float(msg.resolution_m),
                float(msg.origin_x_m),
                float(msg.origin_y_m),
                float(msg.origin_yaw_rad),
                source=f"map #{generation}",
            )
            self.log.info(
                f"map #{generation} received ({grid.cols}×{grid.rows} cells): computing the "
                "path-length fields"
            )
            with self._lock:
                goals = self._goals
            observer = self._solve(grid, goals)
        except _CancelledError:
            return
        except Exception as err:  # a bad map must never stop the worker
            if self._closed:
                return
            self.log.error(
                f"map #{generation} ({msg.width}×{msg.height}) cannot be used: "
                f"{' '.join(str(err).split())}; keeping the previous map"
            )
            return
        with self._lock:
            if generation < self._ready_generation:
                return  # a newer map won the race
            if goals != self._goals:
                # The goal set changed while this map's fields were solved: solve again.
                with self._wake:
                    if self._pending is None:
                        self._pending = (generation, msg)
                        self._wake.notify()
                return
            self._observer = observer
            self._grid = grid
            self._ready_generation = generation
            dropped, self._dropped = self._dropped, 0
        first = not self._map_ready.is_set()
        self._map_ready.set()
        self.log.info(
            f"map #{generation} ready ({grid.cols}×{grid.rows} cells at "
            f"{grid.resolution_m} m){'' if first else '; replaced the previous map'}"
            + (f"; {dropped} poses arrived before it and got no belief" if dropped else "")
        )

    def _observe(self, x_m: float, y_m: float, yaw_rad: float) -> Any:
        observer = self._observer
        assert observer is not None  # update() is only called with a map ready
        return observer(x_m, y_m, yaw_rad)

    # -- time ------------------------------------------------------------------------------
    def _clock(self, t_s: float) -> float:
        """The time of an update, in arrival order (called under the lock).

        Header stamps come from different clocks: AMCL stamps a pose with its laser scan's
        time, RViz stamps a click with "now", so a stamp may be a little older than the last
        one. Within ``time_jump_tolerance_s`` that is arrival order winning over the stamp: the
        update is taken at the last time. A larger jump back is a new run (a bag loop, a
        simulation restart): the old run's belief says nothing about it, so it is reset.
        """
        last = self._last_t
        if last is not None and t_s < last:
            if last - t_s > self.config.time_jump_tolerance_s:
                self.log.warning(
                    f"time went back from {last:.3f} s to {t_s:.3f} s (more than "
                    f"{self.config.time_jump_tolerance_s:g} s): belief reset"
                )
                self.stream.reset()
            else:
                t_s = last
        self._last_t = t_s
        return t_s

    def on_clock(self, t_s: float) -> None:
        """``/clock`` (simulated time): a jump back is a restart, which resets the belief once."""
        try:
            t = float(t_s)
            if not math.isfinite(t):
                return
            with self._lock:
                previous, self._clock_t = self._clock_t, t
                if previous is None or t >= previous:
                    return
                # An update may already have seen the new time (and reset): not twice.
                if self._last_t is not None and self._last_t > t:
                    self.log.warning(
                        f"/clock went back from {previous:.3f} s to {t:.3f} s: belief reset"
                    )
                    self.stream.reset()
                    self._last_t = None
        except Exception as err:
            self.log.error(f"clock message dropped: {err}")

    # -- poses and clicks ------------------------------------------------------------------
    def _frame_drop(self, what: str, frame_id: str, reason: str) -> None:
        key = (what, frame_id)
        n = self._frame_drops.get(key, 0) + 1
        self._frame_drops[key] = n
        if n % _DROP_LOG_EVERY == 1:
            self.log.warning(
                f"{what} in frame {frame_id!r}, not the map frame {self._map_frame!r}: "
                f"{reason}: dropped" + (f" ({n} so far)" if n > 1 else "")
            )

    def _in_map(
        self, what: str, t_s: float, x_m: float, y_m: float, yaw_rad: float, frame_id: str
    ) -> tuple[float, float, float] | None:
        """The pose in the map frame, or None (logged) if it cannot be used."""
        values = (t_s, x_m, y_m, yaw_rad)
        if not all(
            isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
            for v in values
        ):
            self.log.warning(f"{what}: non-finite values {values}: dropped")
            return None
        frame = norm_frame(frame_id)
        if frame in (self._map_frame, ""):
            return x_m, y_m, yaw_rad
        if self.transform is None:
            self._frame_drop(what, frame_id, "no tf (install python3-tf2-ros)")
            return None
        try:
            origin = self.transform(self._map_frame, frame, float(t_s))
        except Exception as err:  # a lookup must never take the node down
            origin = None
            self.log.error(f"transform {frame!r} → {self._map_frame!r} failed: {err}")
        if origin is None:
            self._frame_drop(what, frame_id, "no transform to it is known")
            return None
        return transform_pose_2d(x_m, y_m, yaw_rad, origin)

    def on_pose(self, msg: PoseIn) -> BeliefOut | None:
        """Take a pose; with ``rate_hz == 0`` advance the filter and return the new belief."""
        try:
            pose = self._in_map("pose", msg.t_s, msg.x_m, msg.y_m, msg.yaw_rad, msg.frame_id)
            if pose is None:
                return None
            in_map = PoseIn(msg.t_s, *pose, frame_id=self._map_frame)
            with self._lock:
                self._latest_pose = in_map
            if self.config.rate_hz > 0:
                return None
            return self._update(in_map, msg.t_s)
        except Exception as err:  # the node must survive anything a message can do
            self.log.error(f"pose dropped: {err}")
            return None

    def tick(self, t_s: float) -> BeliefOut | None:
        """Timer callback (``rate_hz > 0``): update with the latest pose at time ``t_s``."""
        try:
            with self._lock:
                pose = self._latest_pose
            if pose is None:
                return None
            return self._update(pose, t_s)
        except Exception as err:
            self.log.error(f"update at {t_s} s failed: {err}")
            return None

    def _update(self, pose: PoseIn, t_s: float) -> BeliefOut | None:
        with self._lock:
            if self._observer is None:
                self._dropped += 1
                if self._dropped == 1:
                    # Once, not per pose: the map's fields can take tens of seconds.
                    self.log.info(
                        "no map yet (not received, or its fields are being computed): "
                        "poses get no belief until one is ready"
                    )
                return None
            t = self._clock(float(t_s))
            try:
                belief = self.stream.update(pose.x_m, pose.y_m, pose.yaw_rad, t)
            except BoirError as err:
                self.log.warning(f"pose at {t:.3f} s dropped: {err}")
                return None
            probs = tuple(float(p) for p in belief.probabilities)
            return BeliefOut(
                t_s=t,
                goal_names=belief.goal_names,
                probabilities=probs,
                most_probable=belief.most_probable,
                markers=goal_markers(self.stream.goals, probs),
            )

    def on_click(self, msg: ClickIn) -> str | None:
        """Take a click; returns the selected goal's name, or None (too far, bad message).

        The click applies at the next update whatever its stamp: its stamp comes from another
        clock than the poses' (RViz's "now"), so it neither moves nor resets the time.
        """
        try:
            point = self._in_map("click", msg.t_s, msg.x_m, msg.y_m, 0.0, msg.frame_id)
            if point is None:
                return None
            x, y, _ = point
            with self._lock:
                goal = self.stream.click((x, y))
            if goal is None:
                self.log.warning(
                    f"click at ({x:.2f}, {y:.2f}) is more than "
                    f"{self.config.click_radius_m} m from every goal: ignored"
                )
            else:
                self.log.info(f"click selects goal {goal!r}")
            return goal
        except Exception as err:
            self.log.error(f"click dropped: {err}")
            return None

    def reset(self) -> None:
        """Back to the uniform belief (keeps the map)."""
        with self._lock:
            self.stream.reset()
            self._last_t = None

    @property
    def belief(self) -> BeliefOut:
        """The current belief (uniform before the first update)."""
        with self._lock:
            b = self.stream.belief
            probs = tuple(float(p) for p in b.probabilities)
            return BeliefOut(
                t_s=b.t_s,
                goal_names=b.goal_names,
                probabilities=probs,
                most_probable=b.most_probable,
                markers=goal_markers(self.stream.goals, probs),
            )

    # -- goal sets -------------------------------------------------------------------------
    @property
    def goals(self) -> tuple[Goal, ...]:
        """The goal set in use, in the belief's order."""
        with self._lock:
            return self._goals

    def on_goals(self, text: str, t_s: float | None = None, source: str = "~goals") -> bool:
        """Replace the goal set by a goal-file YAML document (the ``~goals`` topic's String).

        Goals are matched by name: a goal that stays keeps its probability (and takes the new
        coordinates), a new goal enters with 1/N_new, a goal that is not in the document leaves.
        The fields of the new set are solved on the worker thread (or here when synchronous);
        the belief changes when they are ready. Returns False (and logs why) for a document that
        cannot be used: not YAML, not a goal file, fewer than two goals, or a goal in a
        different frame.
        """
        from boir.io.goals import parse_goals

        try:
            goal_set = parse_goals(text, source=source)
        except BoirError as err:
            self.log.error(f"goal set dropped: {' '.join(str(err).split())}")
            return False
        if norm_frame(goal_set.frame_id) not in (self._map_frame, ""):
            self.log.error(
                f"goal set in frame {goal_set.frame_id!r}, not the map frame "
                f"{self._map_frame!r}: dropped"
            )
            return False
        if t_s is not None and not (isinstance(t_s, (int, float)) and math.isfinite(t_s)):
            self.log.error(f"goal set at time {t_s!r}: not a finite time; dropped")
            return False
        with self._wake:
            self._pending_goals = (tuple(goal_set.goals), t_s, source)
            self._wake.notify()
        if self._synchronous:
            self._process_goals()
        return True

    def _process_goals(self) -> None:
        with self._wake:
            job, self._pending_goals = self._pending_goals, None
        if job is None:
            return
        wanted, _stamp_s, source = job  # arrival order: the stamp is not used
        with self._lock:
            old = self._goals
            grid = self._grid
        by_name = {g.name: g for g in wanted}
        # The stream's order after the change: the goals that stay, then the new ones.
        kept = tuple(by_name[g.name] for g in old if g.name in by_name)
        added = tuple(g for g in wanted if g.name not in {k.name for k in kept})
        removed = [g.name for g in old if g.name not in by_name]
        goals = kept + added
        try:
            observer = None if grid is None else self._solve(grid, goals)
        except Exception as err:  # a bad goal must never stop the worker
            self.log.error(
                f"goal set from {source} cannot be used: {' '.join(str(err).split())}; "
                "keeping the previous goals"
            )
            return
        with self._lock:
            if self._grid is not grid:
                # A new map arrived meanwhile; its job solves the fields for the new goals.
                observer = None if self._grid is None else self._solve(self._grid, goals)
            # Arrival order (see the module notes): the change happens at the last update's time.
            t = self._last_t if self._last_t is not None else 0.0
            # As the trial replay (recognizers.run) and boir recognize do it: removals first, so
            # that a new goal enters at 1/N of the new set; additions first only where the
            # removals would leave fewer goals than the recogniser needs.
            needs = min_goals_of(self.stream.recognizer)
            removals_first = len(old) - len(removed) >= needs
            try:
                if removals_first:
                    for name in removed:
                        self.stream.remove_goal(name, t, observe=self._observe)
                for goal in added:
                    self.stream.add_goal(goal, t, observe=self._observe)
                if not removals_first:
                    for name in removed:
                        self.stream.remove_goal(name, t, observe=self._observe)
            except BoirError as err:
                self.log.error(f"goal set from {source}: {err}; resetting to it")
                self._goals = goals
                self._observer = observer
                self._rebuild_stream()
                return
            self._goals = goals
            if observer is not None:
                self._observer = observer
            if self.stream.goal_names != tuple(g.name for g in goals):  # pragma: no cover
                self._rebuild_stream()
        self.log.info(
            f"goal set from {source}: {', '.join(g.name for g in goals)}"
            + (f" (added {', '.join(g.name for g in added)})" if added else "")
            + (f" (removed {', '.join(removed)})" if removed else "")
        )

    def _rebuild_stream(self) -> None:
        # Called under the lock: a fresh stream over the current goal set (uniform belief).
        self.stream = self.config.make_stream(self._observe, self._goals)

    def close(self, timeout_s: float = 1.0) -> None:
        """Stop at once: the field solver's helper process (killed by its PID), then the worker."""
        with self._wake:
            self._closed = True
            self._pending = None
            helper = self._helper
            self._wake.notify_all()
        if helper is not None:
            helper.kill()
        if self._worker is not None and self._worker is not threading.current_thread():
            self._worker.join(timeout=timeout_s)
        if self._cache_dir is not None:
            shutil.rmtree(self._cache_dir, ignore_errors=True)
