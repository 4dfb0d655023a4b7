"""fricxr.surface"""
