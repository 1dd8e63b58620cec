sphocc-radius-factor 1
key c1836cc7a4ba7477a31a22a2239cb10f
bits 3fe8f10cc0000000
factor 0x1.8f10ccp-1
