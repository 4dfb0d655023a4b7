"""fricxr.io"""
