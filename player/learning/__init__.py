"""player/learning"""
