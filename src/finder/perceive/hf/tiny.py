"""Tiny randomly initialised checkpoints of every supported architecture (tests, benchmarks).

No vision weights can be downloaded on the project's machines, so the tests and
``benchmarks/bench_detectors.py`` build each architecture from its config class with
tiny sizes, give it an offline tokenizer made from a vocabulary written here, and
``save_pretrained`` model and processor to a folder. That folder then goes through
exactly the loading code a user's real download goes through (``model_path=folder``).
The outputs are meaningless; shapes, plumbing and post-processing are real.
"""

from __future__ import annotations

import json
from pathlib import Path

ARCHS = ("sam3", "owlv2", "grounding_dino", "sam", "sam2")
CLIP_TEXT_LEN = 16


def _bytes_to_unicode() -> dict[int, str]:
    """GPT-2/CLIP's byte -> printable character table (byte-level BPE alphabet)."""
    bs = list(range(ord("!"), ord("~") + 1)) + list(range(0xA1, 0xAD)) + list(range(0xAE, 0x100))
    cs, n = bs[:], 0
    for b in range(256):
        if b not in bs:
            bs.append(b)
            cs.append(256 + n)
            n += 1
    return dict(zip(bs, map(chr, cs), strict=True))


def clip_tokenizer(max_length: int = CLIP_TEXT_LEN):
    """A character-level CLIP BPE tokenizer (no merges). Ids 0..511 are characters and
    the special tokens come last, so no sequence starts with id 0 (OWLv2 treats a query
    whose first id is 0 as padding)."""
    from transformers import CLIPTokenizer

    chars = sorted(set(_bytes_to_unicode().values()))
    vocab = {c: i for i, c in enumerate(chars)}
    vocab.update({c + "</w>": len(chars) + i for i, c in enumerate(chars)})
    vocab["<|startoftext|>"] = len(vocab)
    vocab["<|endoftext|>"] = len(vocab)
    return CLIPTokenizer(vocab=vocab, merges=[], model_max_length=max_length)


def bert_tokenizer():
    """A WordPiece tokenizer whose [CLS], [SEP], '.' and '?' have BERT's ids (101, 102, 1012,
    1029): Grounding DINO hard-codes those ids to split the caption into phrases.
    Letters and '##'-letters make any lower-case word tokenizable."""
    from transformers import BertTokenizer

    fixed = {0: "[PAD]", 100: "[UNK]", 101: "[CLS]", 102: "[SEP]", 103: "[MASK]", 1012: ".", 1029: "?"}
    letters = [chr(c) for c in range(ord("a"), ord("z") + 1)]
    extra = iter([*letters, *("##" + c for c in letters), *"0123456789,-'"])
    vocab = {}
    for i in range(1100):
        tok = fixed.get(i) or (next(extra, None) if i >= 200 else None) or f"[unused{i}]"
        vocab[tok] = i
    return BertTokenizer(vocab=vocab, model_max_length=256)


def _sam3(folder: Path) -> None:
    from transformers import CLIPTextConfig, Sam3Config, Sam3Model, Sam3VisionConfig, Sam3ViTConfig

    tok = clip_tokenizer(32)
    n = len(tok)
    vit = Sam3ViTConfig(
        hidden_size=32,
        intermediate_size=64,
        num_hidden_layers=2,
        num_attention_heads=2,
        image_size=112,
        patch_size=14,
        window_size=4,
        global_attn_indexes=[1],
        pretrain_image_size=112,
    )
    small = dict(hidden_size=32, num_attention_heads=2, intermediate_size=64)
    cfg = Sam3Config(
        vision_config=Sam3VisionConfig(
            backbone_config=vit, fpn_hidden_size=32, backbone_feature_sizes=[[32, 32], [16, 16], [8, 8]]
        ),
        text_config=CLIPTextConfig(
            vocab_size=n,
            hidden_size=32,
            intermediate_size=64,
            projection_dim=32,
            num_hidden_layers=1,
            num_attention_heads=2,
            max_position_embeddings=32,
            bos_token_id=n - 2,
            eos_token_id=n - 1,
            pad_token_id=n - 1,
        ),
        geometry_encoder_config=dict(num_layers=1, **small),
        detr_encoder_config=dict(num_layers=1, **small),
        detr_decoder_config=dict(num_layers=1, num_queries=12, **small),
        mask_decoder_config=dict(hidden_size=32, num_attention_heads=2),
    )
    Sam3Model(cfg).save_pretrained(folder)
    tok.save_pretrained(folder)
    _write_image_config(folder, "Sam3ImageProcessor", "Sam3Processor", 112, (0.5,) * 3, (0.5,) * 3)


def _owlv2(folder: Path) -> None:
    from transformers import Owlv2Config, Owlv2ForObjectDetection, Owlv2Processor
    from transformers.models.owlv2.image_processing_pil_owlv2 import Owlv2ImageProcessorPil

    tok = clip_tokenizer()
    n = len(tok)
    cfg = Owlv2Config(
        text_config=dict(
            vocab_size=n,
            hidden_size=32,
            intermediate_size=64,
            num_hidden_layers=1,
            num_attention_heads=2,
            max_position_embeddings=CLIP_TEXT_LEN,
            bos_token_id=n - 2,
            eos_token_id=n - 1,
            pad_token_id=n - 1,
        ),
        vision_config=dict(
            hidden_size=32,
            intermediate_size=64,
            num_hidden_layers=1,
            num_attention_heads=2,
            image_size=64,
            patch_size=8,
        ),
        projection_dim=32,
    )
    Owlv2ForObjectDetection(cfg).save_pretrained(folder)
    Owlv2Processor(
        image_processor=Owlv2ImageProcessorPil(size={"height": 64, "width": 64}), tokenizer=tok
    ).save_pretrained(folder)


def _grounding_dino(folder: Path) -> None:
    from transformers import (
        BertConfig,
        GroundingDinoConfig,
        GroundingDinoForObjectDetection,
        GroundingDinoProcessor,
        SwinConfig,
    )
    from transformers.models.grounding_dino.image_processing_pil_grounding_dino import GroundingDinoImageProcessorPil

    cfg = GroundingDinoConfig(
        backbone_config=SwinConfig(
            image_size=64,
            patch_size=4,
            embed_dim=8,
            depths=[1, 1, 1, 1],
            num_heads=[1, 1, 1, 1],
            window_size=2,
            out_indices=[2, 3, 4],  # type: ignore[call-arg]  # set via BackboneConfigMixin; transformers 5 types only _out_indices
        ),
        text_config=BertConfig(
            vocab_size=1100,
            hidden_size=32,
            num_hidden_layers=1,
            num_attention_heads=2,
            intermediate_size=32,
            max_position_embeddings=64,
        ),
        num_queries=20,
        encoder_layers=1,
        decoder_layers=2,
        encoder_ffn_dim=32,
        decoder_ffn_dim=32,
        d_model=32,
        encoder_attention_heads=2,
        decoder_attention_heads=2,
        max_text_len=48,
        encoder_n_points=2,
        decoder_n_points=2,
    )
    GroundingDinoForObjectDetection(cfg).save_pretrained(folder)
    ip = GroundingDinoImageProcessorPil(size={"shortest_edge": 64, "longest_edge": 96})
    GroundingDinoProcessor(image_processor=ip, tokenizer=bert_tokenizer()).save_pretrained(folder)


def _sam(folder: Path) -> None:
    from transformers import (
        SamConfig,
        SamMaskDecoderConfig,
        SamModel,
        SamProcessor,
        SamPromptEncoderConfig,
        SamVisionConfig,
    )
    from transformers.models.sam.image_processing_pil_sam import SamImageProcessorPil

    cfg = SamConfig(
        vision_config=SamVisionConfig(
            hidden_size=32,
            output_channels=32,
            num_hidden_layers=2,
            num_attention_heads=2,
            image_size=64,
            patch_size=8,
            window_size=4,
            global_attn_indexes=[1],
            num_pos_feats=16,
            mlp_dim=64,
        ),
        prompt_encoder_config=SamPromptEncoderConfig(
            hidden_size=32, image_size=64, patch_size=8, mask_input_channels=4
        ),
        mask_decoder_config=SamMaskDecoderConfig(
            hidden_size=32, mlp_dim=64, num_hidden_layers=1, num_attention_heads=2, iou_head_hidden_dim=32
        ),
    )
    SamModel(cfg).save_pretrained(folder)
    ip = SamImageProcessorPil(
        size={"longest_edge": 64},
        pad_size={"height": 64, "width": 64},
        mask_size={"longest_edge": 16},
        mask_pad_size={"height": 16, "width": 16},
    )
    SamProcessor(image_processor=ip).save_pretrained(folder)


def _sam2(folder: Path) -> None:
    from transformers import (
        Sam2Config,
        Sam2HieraDetConfig,
        Sam2MaskDecoderConfig,
        Sam2Model,
        Sam2PromptEncoderConfig,
        Sam2VisionConfig,
    )

    hiera = Sam2HieraDetConfig(
        hidden_size=8,
        image_size=[64, 64],
        blocks_per_stage=[1, 1, 2, 1],
        embed_dim_per_stage=[8, 16, 32, 64],
        num_attention_heads_per_stage=[1, 1, 1, 1],
        window_size_per_stage=[2, 2, 2, 2],
        global_attention_blocks=[3],
        window_positional_embedding_background_size=[2, 2],
    )
    cfg = Sam2Config(
        vision_config=Sam2VisionConfig(
            backbone_config=hiera,
            backbone_channel_list=[64, 32, 16, 8],
            backbone_feature_sizes=[[16, 16], [8, 8], [4, 4]],
            fpn_hidden_size=32,
        ),
        prompt_encoder_config=Sam2PromptEncoderConfig(
            hidden_size=32, image_size=64, patch_size=16, mask_input_channels=4
        ),
        mask_decoder_config=Sam2MaskDecoderConfig(
            hidden_size=32, mlp_dim=64, num_hidden_layers=1, num_attention_heads=2, iou_head_hidden_dim=32
        ),
    )
    Sam2Model(cfg).save_pretrained(folder)
    _write_image_config(folder, "Sam2ImageProcessor", "Sam2Processor", 64, (0.485, 0.456, 0.406), (0.229, 0.224, 0.225))


def _write_image_config(folder: Path, image_cls: str, proc_cls: str, size: int, mean, std) -> None:
    """The processor config transformers would save (its processor class needs torchvision)."""
    ip = {
        "image_processor_type": image_cls,
        "size": {"height": size, "width": size},
        "image_mean": list(mean),
        "image_std": list(std),
        "do_rescale": True,
        "rescale_factor": 1 / 255,
        "do_normalize": True,
        "do_resize": True,
    }
    (folder / "processor_config.json").write_text(
        json.dumps({"image_processor": ip, "processor_class": proc_cls}, indent=1)
    )


def build_tiny(arch: str, folder: str | Path, seed: int = 0) -> Path:
    """Write a tiny random ``arch`` checkpoint (one of ``ARCHS``) into ``folder``."""
    import torch

    if arch not in ARCHS:
        raise ValueError(f"unknown architecture {arch!r}; one of {ARCHS}")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    torch.manual_seed(seed)
    globals()[f"_{arch}"](folder)
    return folder
