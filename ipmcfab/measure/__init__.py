"""Measurements from the lab: video tracking of the robot, speed from tracked positions, and the
durable record of a campaign's trials."""

from ipmcfab.measure.speed import (
    PositionSeries,
    SpeedResult,
    read_positions_csv,
    speed_from_positions,
    write_positions_csv,
)
from ipmcfab.measure.tracking import TrackOptions, TrackResult, track_video
from ipmcfab.measure.trial_log import read_log, writer_lock
from ipmcfab.measure.trials import (
    CampaignConfig,
    CampaignState,
    Suggestion,
    Trial,
    load_campaign,
    new_campaign,
    record_trial,
)

__all__ = [
    "PositionSeries",
    "SpeedResult",
    "read_positions_csv",
    "speed_from_positions",
    "write_positions_csv",
    "TrackOptions",
    "TrackResult",
    "track_video",
    "read_log",
    "writer_lock",
    "CampaignConfig",
    "CampaignState",
    "Suggestion",
    "Trial",
    "load_campaign",
    "new_campaign",
    "record_trial",
]
