# @package _global_
# AO-IPDQN as shipped: every deviation of docs/agents.md and docs/system-model.md on (nothing changed).
