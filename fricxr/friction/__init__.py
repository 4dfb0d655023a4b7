"""fricxr.friction"""
