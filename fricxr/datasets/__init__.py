"""fricxr.datasets"""
