backend: tensorboard
project: ris-torchrl
