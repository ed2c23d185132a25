"""Panels and operators of the Properties editor."""
