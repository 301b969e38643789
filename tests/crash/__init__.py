"""Crash tests: a real `executive serve` subprocess SIGKILLed at random moments."""
