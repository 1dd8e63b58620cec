sphocc-radius-factor 1
key ebd6a24c2dbbd26335df231cac10a100
bits 3fee3c0660000000
factor 0x1.e3c066p-1
