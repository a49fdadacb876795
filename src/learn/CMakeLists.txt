# clearbag_learn: data sets, preprocessing, augmentations, networks, training, metrics, learned
# planners. LibTorch stays inside this module.
