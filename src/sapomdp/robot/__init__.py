"""Arm backends behind one protocol (:class:`sapomdp.autonomy.arm.ArmBackend`)."""
