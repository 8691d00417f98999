"""A tiny random Llama with a real tokenizer and chat template, built offline.

Tests (and training smoke runs) need a model directory that loads with
``AutoTokenizer`` / ``AutoModelForCausalLM`` exactly like a downloaded one, but
no weights can be downloaded. So we train a small byte-level BPE tokenizer on a
few texts and save a randomly initialised ``LlamaForCausalLM`` next to it. Its
answers are gibberish; its shapes, padding, chat template and generation path
are the real ones.
"""

from __future__ import annotations

from pathlib import Path

# Special tokens, in id order (ids 0..len-1). "<|end|>" closes every turn and is
# the eos token, so generation stops where an assistant turn ends.
PAD, BOS, EOS = "<pad>", "<s>", "<|end|>"
ROLE_TOKENS = ("<|system|>", "<|user|>", "<|assistant|>")
SPECIAL_TOKENS = [PAD, BOS, EOS, *ROLE_TOKENS]

# A system or user turn is "<|role|>\n{content}<|end|>\n"; an assistant turn is "<|assistant|>{content}<|end|>\n",
# with nothing between the role token and the answer. Why: the generation prompt ends where the answer starts,
# and a special token is the one boundary every pre-tokenizer keeps. With a newline there, the answer's first
# piece is "\nat" in training (pieces=atoms merges a newline into the word after it) but the prompt ends in a
# lone "\n" at inference, so the model's first token was always one it had never been trained to follow.
# The {% generation %} markers let TRL compute an assistant-only loss mask (return_assistant_tokens_mask).
CHAT_TEMPLATE = (
    "{{ bos_token }}"
    "{% for message in messages %}"
    "{% if message['role'] not in ['system', 'user', 'assistant'] %}"
    "{{ raise_exception('unknown role: ' + message['role']) }}"
    "{% endif %}"
    "{% if message['role'] == 'assistant' %}"
    "{{ '<|assistant|>' }}"
    "{% generation %}{{ message['content'] + '<|end|>' }}{% endgeneration %}{{ '\n' }}"
    "{% else %}"
    "{{ '<|' + message['role'] + '|>\n' + message['content'] + '<|end|>\n' }}"
    "{% endif %}"
    "{% endfor %}"
    "{% if add_generation_prompt %}{{ '<|assistant|>' }}{% endif %}"
)


def build_tiny_model(
    out_dir: str | Path,
    texts: list[str],
    vocab_size: int = 512,
    hidden_size: int = 64,
    layers: int = 2,
    heads: int = 4,
    seed: int = 0,
    max_positions: int = 2048,
    init_std: float = 0.02,
    pieces: str = "gpt2",
    architecture: str = "llama",
    kv_heads: int | None = None,
    intermediate_size: int | None = None,
    model_vocab_size: int | None = None,
) -> Path:
    """Train a tokenizer on ``texts``, make a random Llama of the given size, save both in ``out_dir``.

    ``vocab_size`` is the BPE target; byte-level BPE always has the 256 byte
    symbols plus the special tokens, so the real size may be smaller when the
    texts are too few to learn that many merges. ``init_std`` is the weight
    init scale: the usual 0.02 suits training; a random model that large
    mostly repeats one token, so tests that want varied (still meaningless)
    answers pass about 0.2. ``pieces`` is what BPE may merge within: ``gpt2``, the
    GPT-2 byte-level regex (letters, digits and punctuation apart: ``(on-table b1)``
    is seven pieces), or ``atoms``, whole parts of PDDL text (``(on-table``, `` b1)``:
    an atom is one token per part once the vocabulary holds them, so a small model
    reads a state in a third of the tokens). ``architecture``: ``llama`` (the base_model
    stage's) or ``qwen2`` (Qwen2.5's layers, for benchmarks/gpu_check.py's Qwen-shaped model);
    ``kv_heads`` (grouped-query attention) and ``intermediate_size`` default to ``heads`` and
    twice ``hidden_size``; ``model_vocab_size`` (at least the tokenizer's) gives the embedding a
    real model's rows, which a speed check must pay for (the tokenizer uses only its own ids).
    Returns ``out_dir``.
    """
    import torch
    from tokenizers import Regex, Tokenizer, decoders, models, pre_tokenizers, trainers
    from transformers import GenerationConfig, PreTrainedTokenizerFast

    config_class = _config_class(architecture)  # a wrong name fails before any work
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)

    # Byte-level BPE: every string is encodable, no unknown token needed.
    core = Tokenizer(models.BPE())
    if pieces == "atoms":
        # A piece: an optional space or newline, then "(" and a name with its closing parentheses, or a lone
        # parenthesis, or whitespace. Bytes are mapped after the split, so any text still encodes.
        core.pre_tokenizer = pre_tokenizers.Sequence(
            [
                pre_tokenizers.Split(Regex(r"\s?\(?[^\s()]+\)*|\s?[()]+|\s"), behavior="isolated"),
                pre_tokenizers.ByteLevel(add_prefix_space=False, use_regex=False),
            ]
        )
    elif pieces == "gpt2":
        core.pre_tokenizer = pre_tokenizers.ByteLevel(add_prefix_space=False)
    else:
        raise ValueError(f"pieces: expected gpt2 or atoms, got {pieces!r}")
    core.decoder = decoders.ByteLevel()
    trainer = trainers.BpeTrainer(
        vocab_size=max(vocab_size, 256 + len(SPECIAL_TOKENS)),
        special_tokens=SPECIAL_TOKENS,
        initial_alphabet=pre_tokenizers.ByteLevel.alphabet(),
        show_progress=False,
    )
    core.train_from_iterator(list(texts) or [""], trainer=trainer)

    tokenizer = PreTrainedTokenizerFast(
        tokenizer_object=core,
        bos_token=BOS,
        eos_token=EOS,
        pad_token=PAD,
        additional_special_tokens=list(ROLE_TOKENS),
        padding_side="left",  # decoder-only generation pads on the left
        model_max_length=max_positions,
    )
    tokenizer.chat_template = CHAT_TEMPLATE
    tokenizer.save_pretrained(out)

    config = config_class(
        vocab_size=max(len(tokenizer), model_vocab_size or 0),
        hidden_size=hidden_size,
        intermediate_size=intermediate_size or hidden_size * 2,
        num_hidden_layers=layers,
        num_attention_heads=heads,
        num_key_value_heads=kv_heads or heads,
        max_position_embeddings=max_positions,
        bos_token_id=tokenizer.bos_token_id,
        eos_token_id=tokenizer.eos_token_id,
        pad_token_id=tokenizer.pad_token_id,
        tie_word_embeddings=True,
        initializer_range=init_std,
    )
    torch.manual_seed(seed)
    from transformers import AutoModelForCausalLM

    model = AutoModelForCausalLM.from_config(config)
    model.generation_config = GenerationConfig(
        bos_token_id=tokenizer.bos_token_id,
        eos_token_id=tokenizer.eos_token_id,
        pad_token_id=tokenizer.pad_token_id,
    )
    model.save_pretrained(out)
    return out


def _config_class(architecture: str):
    from transformers import LlamaConfig, Qwen2Config

    configs = {"llama": LlamaConfig, "qwen2": Qwen2Config}
    if architecture not in configs:
        raise ValueError(f"architecture: expected one of {', '.join(configs)}, got {architecture!r}")
    return configs[architecture]
