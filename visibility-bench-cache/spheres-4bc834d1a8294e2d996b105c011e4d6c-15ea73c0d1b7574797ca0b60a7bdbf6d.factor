sphocc-radius-factor 1
key 15ea73c0d1b7574797ca0b60a7bdbf6d
bits 3fef97af80000000
factor 0x1.f97af8p-1
