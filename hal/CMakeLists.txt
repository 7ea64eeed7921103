# HAL: interfaces the firmware core sees, and their implementations.
# The CAN codec builds everywhere; the SocketCAN transport only on Linux hosts.
