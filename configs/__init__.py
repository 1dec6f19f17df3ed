"""Configs shipped with supercav (installed as package data)."""
