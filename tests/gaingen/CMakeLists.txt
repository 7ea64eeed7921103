# tests for gaingen
