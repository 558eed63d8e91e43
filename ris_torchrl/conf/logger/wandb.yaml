backend: wandb
project: ris-torchrl
mode: offline
