"""Real open-vocabulary detectors through Hugging Face transformers.

Registry names (kind ``detector``):

- ``sam3``           text-prompted instance masks (``Sam3Model``), weights ``facebook/sam3`` (gated);
- ``owlv2``          phrase-conditioned boxes (``Owlv2ForObjectDetection``),
                     weights ``google/owlv2-base-patch16-ensemble``;
- ``grounding_dino`` phrase-grounded boxes (``GroundingDinoForObjectDetection``),
                     weights ``IDEA-Research/grounding-dino-tiny``.

The box detectors turn boxes into masks with a box-prompted SAM / SAM2
(``segmenter="sam"|"sam2"``) or, by default, with the depth inside the box
(``box_to_mask``). Options common to all: ``base.HFDetector``.

Importing this package registers the three names and imports neither torch nor
transformers; those load on the first ``detect``. Without them, creating a detector
raises a ConfigError that says to ``pip install -e ".[detectors]"``.
"""

from finder.perceive.hf import grounding_dino, owlv2, sam3  # noqa: F401  (registration)
from finder.perceive.hf.base import HFDetector
from finder.perceive.hf.grounding_dino import GroundingDinoDetector
from finder.perceive.hf.owlv2 import Owlv2Detector
from finder.perceive.hf.sam3 import Sam3Detector

__all__ = ["GroundingDinoDetector", "HFDetector", "Owlv2Detector", "Sam3Detector"]
