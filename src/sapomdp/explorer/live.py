"""The run explorer live: a step observer (:class:`~sapomdp.autonomy.episode.StepObserver`)
that logs every step to the web viewer as it happens (``sapomdp demo --live``,
``sapomdp teleop --live``, ``sapomdp ros --live``), sent every
:data:`~sapomdp.explorer.recording.LIVE_BATCH_STEPS` steps, at most every
:data:`~sapomdp.explorer.recording.LIVE_BATCH_INTERVAL_S` of wall time. A step whose ``t``
does not follow the last one starts a new episode (a teleop reset, the ROS node's next
episode), shown as its own recording. A step's goal points are read from its
``episode.jsonl`` line
(``goal_points``), as ``sapomdp view`` reads them afterwards; objects that appear get their
bar and series from that step on, and the layout (the bar chart's title names the bars) is
sent again with them. The layout is the viewer's for every episode of the run (Rerun keeps
one per application): it names the objects of the newest episode."""

from __future__ import annotations

from sapomdp.autonomy.loop import SharedControlLoop
from sapomdp.autonomy.run_directory import StepRecord
from sapomdp.config import SAConfig
from sapomdp.explorer.episodes import goal_points_of
from sapomdp.explorer.recording import EpisodeRecorder, blueprint, new_stream, timing_of
from sapomdp.explorer.viewer import live_stream


def log_live_step(recorder: EpisodeRecorder, record: StepRecord, loop: SharedControlLoop) -> None:
    """Log a step as it happens: its planner's root statistics, the arbitration in force (a
    teleop session may switch assistance off) and the step's goal points (objects that appear
    grow the bars and series)."""
    goals = goal_points_of(record.to_json())
    recorder.log_step(record, timing_of(record), loop.arbitrator.mode, goals)


class LiveExplorer:
    """Serves the web viewer on ``web_port`` (0: a free port) and logs each step to it.

    Attributes:
        served: the running viewer (``served.web_url`` is the address to open).
    """

    def __init__(self, config: SAConfig, label: str, web_port: int) -> None:
        self.config = config
        self.label = label
        stream, self.served = live_stream(label, config, False, web_port)
        self._recorder = EpisodeRecorder(stream, config, None)
        self._streams = [stream]
        self._last_t = 0

    @property
    def episodes(self) -> int:
        """Episodes logged so far."""
        return len(self._streams)

    def on_step(self, record: StepRecord, loop: SharedControlLoop) -> None:
        """Log ``record`` with the arbitration in force (a teleop session may switch
        assistance off)."""
        if record.t <= self._last_t:  # the loop was reset: a new episode
            self._recorder.finish()
            stream = new_stream(f"{self.label} episode {len(self._streams) + 1}")
            stream.connect_grpc(self.served.source_url)
            self._streams.append(stream)
            grown = self._recorder.names
            self._recorder = EpisodeRecorder(stream, self.config, None)
            if grown != self._recorder.names:  # the layout named the last episode's objects
                stream.send_blueprint(blueprint(False, self._recorder.names))
        log_live_step(self._recorder, record, loop)
        self._last_t = record.t

    def close(self) -> None:
        """Flush; the viewer keeps serving while this process runs."""
        self._recorder.finish()
