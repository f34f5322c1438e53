"""A labelled set of purpose phrases (objects named by their use, issue 26 deliverable 3).

Each case is (query, the vocabulary categories that may serve it). The list was written by
hand for calibration and evaluation only: ``finder.language.purpose`` never reads it. Every
other case (even positions) calibrates the threshold (``CALIBRATION``); the rest are held out
for the report (``HELD_OUT``; benchmarks/bench_purpose.py prints both).
"""

from __future__ import annotations

Case = tuple[str, frozenset[str]]


def _f(*cats: str) -> frozenset[str]:
    return frozenset(cats)


SEATS = _f("chair", "sofa", "armchair", "stool", "bench", "office chair", "ottoman")
SURFACES = _f("table", "coffee table", "side table", "nightstand", "desk", "counter", "dining table", "console table")

CASES: list[Case] = [
    ("something to light the room with", _f("lamp", "floor lamp", "candle")),
    ("where the dirty plates go", _f("dishwasher", "sink")),
    ("a place to hang my jacket", _f("coat rack", "wardrobe")),
    ("something to wipe my hands on", _f("towel")),
    ("a place to lie down", _f("bed", "sofa")),
    ("somewhere to sit", SEATS),
    ("something to sleep on", _f("bed", "sofa")),
    ("something to keep food cold", _f("fridge")),
    ("something to boil water in", _f("kettle", "pot")),
    ("something to cut vegetables on", _f("cutting board", "counter")),
    ("something to drink coffee from", _f("mug", "cup")),
    ("something to drink water from", _f("glass", "cup", "mug", "bottle")),
    ("somewhere to wash my hands", _f("sink")),
    ("something to dry myself with after a bath", _f("towel")),
    ("somewhere to throw away rubbish", _f("trash can")),
    ("a place to put my books", _f("bookshelf", "shelf")),
    ("something to store clothes in", _f("wardrobe", "dresser", "cabinet")),
    ("something to put flowers in", _f("vase", "pot")),
    ("something to rest my head on", _f("pillow")),
    ("something to keep me warm in bed", _f("blanket")),
    ("something to watch the news on", _f("tv")),
    ("something to tell the time", _f("clock", "phone")),
    ("something to call my mother with", _f("phone")),
    ("something to type on", _f("keyboard", "laptop")),
    ("something to bake bread in", _f("oven")),
    ("something to toast bread", _f("toaster")),
    ("something to heat up leftovers", _f("microwave", "oven", "stove")),
    ("something to fry an egg in", _f("pan", "stove")),
    ("something to brush my teeth with", _f("toothbrush")),
    ("something to wash my clothes", _f("washing machine")),
    ("something to wash the dishes", _f("dishwasher", "sink", "soap")),
    ("somewhere to take a shower", _f("shower", "bathtub")),
    ("a place to take a bath", _f("bathtub")),
    ("somewhere to eat dinner", _f("dining table", "table")),
    ("a place to write letters", _f("desk", "table", "notebook")),
    ("something to listen to music with", _f("speaker", "phone")),
    ("something to play music on", _f("piano", "speaker", "phone")),
    ("something to look at myself in", _f("mirror")),
    ("something to cool the room", _f("fan")),
    ("something to heat the room", _f("radiator", "fireplace")),
    ("something to carry my things on my back", _f("backpack", "bag")),
    ("something to make coffee with", _f("coffee maker", "kettle")),
    ("something for brewing tea", _f("teapot", "kettle")),
    ("something to read", _f("book", "magazine")),
    ("something to take notes in", _f("notebook")),
    ("something for the kids to play with", _f("toy", "ball")),
    ("a place to put my feet up", _f("ottoman", "stool", "coffee table")),
    ("something to cover the window", _f("curtain")),
    ("something to print documents", _f("printer")),
    ("where the shoes go", _f("shoe rack")),
    ("something to change the tv channel", _f("remote")),
    ("something to serve soup in", _f("bowl", "pot")),
    ("something to eat dinner off", _f("plate", "bowl", "dining table", "table")),
    ("something to wipe my feet on", _f("rug")),
    ("where the dirty laundry goes", _f("basket", "washing machine")),
    ("something to keep jam in", _f("jar")),
    ("something to pour wine from", _f("bottle")),
    ("somewhere to put my coffee cup down", SURFACES),
]

CALIBRATION: list[Case] = CASES[0::2]
HELD_OUT: list[Case] = CASES[1::2]
