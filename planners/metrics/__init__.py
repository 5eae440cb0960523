"""nuPlan closed-loop metrics (CLS-NR) on simulated episodes."""

from planners.metrics.closed_loop import ClosedLoopMetrics, closed_loop_metrics
from planners.metrics.episode import ClosedLoopEpisode, episode_from_path
from planners.metrics.functional import aggregate_scores, cls_nr_score, score_episode

__all__ = [
    "ClosedLoopEpisode",
    "ClosedLoopMetrics",
    "aggregate_scores",
    "closed_loop_metrics",
    "cls_nr_score",
    "episode_from_path",
    "score_episode",
]
