"""Online adaptation: the AI's kicker and redirect models corrected by every kick it sees in play.

``observer.KickObserver`` turns the world model's kicks into measurements (vision and our own
commands only); ``learner.Adaptation`` fuses them (a bounded, gated Kalman filter) and gives the
beliefs back; ``store`` keeps the learnt state in a file across episodes and runs.
"""
