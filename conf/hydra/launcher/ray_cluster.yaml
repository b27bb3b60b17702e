# Hydra's Ray launcher joining an existing cluster (ray start --head on the head node first):
# address=auto joins the one this machine is part of, or give the head's address
# (hydra.launcher.ray.init.address=HEAD:6379). The launcher's default object store size is for
# a local instance; Ray refuses one when connecting, so it is left to the cluster.
defaults:
  - ray

ray:
  init:
    address: auto
    object_store_memory: null
