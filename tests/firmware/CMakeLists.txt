# tests for firmware
