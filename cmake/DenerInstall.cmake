# install rules: owned by a helper
