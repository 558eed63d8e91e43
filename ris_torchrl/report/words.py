"""The words the figures use for a config path (no torch, no matplotlib); a method's display name
is its config's ``algo.label``."""

AXIS_WORDS = {
    "algo.name": "method",
    "scenario.name": "scenario",
    "ablation.name": "deviation switched back",
    "env.omega": "energy weight omega (J)",
    "env.z_min": "data per upload Z_min (bit)",
    "env.e_max": "device energy buffer E_max (J)",
    "env.phase": "RIS phase controller",
    "algo.actor_lr": "actor learning rate",
    "algo.critic_lr": "critic learning rate",
    "algo.ris_waypoint": "flies to the serving RIS",
    "algo.schedule": "Greedy schedules",
}
