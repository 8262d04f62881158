"""Tactics: single-robot behaviours with parameters, built on the skills (CMDragons' STP).

Each tactic is a ``sslcombo.stp.play.Tactic``: ``tick(world, robot) -> TacticOutput(command,
status, debug, note)``. Our team's: ``PrepareKick``, ``Pass``, ``Shoot``, ``PositionForRedirect``,
``PositionForShot``, ``ReceiveAndRedirect`` (B's direct play, and C's one-touch shot), ``Hold``. The
opponents': ``Stand``, ``Goalie``, ``Intercept`` (intercept a moving ball, else mark).
"""
