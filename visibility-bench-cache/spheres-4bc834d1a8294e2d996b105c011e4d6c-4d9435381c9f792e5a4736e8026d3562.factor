sphocc-radius-factor 1
key 4d9435381c9f792e5a4736e8026d3562
bits 3feb8ff300000000
factor 0x1.b8ff3p-1
