backend: csv             # csv | tensorboard | wandb (TorchRL loggers)
project: ris-torchrl
