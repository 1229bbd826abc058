# `python -m lcdicd_zoo train model=generic_ae`: the generic AE (settings under generic_ae.*, conf/generic_ae.yaml).
name: generic_ae
