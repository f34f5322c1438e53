"""LLM/VLM backends for the model-backed stages (registry kind "model").

- ``base``: the ``ChatModel`` interface (messages with text and images -> one JSON object
  under a schema, plus ``Usage``), ``ModelError``;
- ``openai_backend`` ("openai"): any OpenAI-compatible server (OpenAI, vLLM, Ollama,
  llama.cpp, cloud gateways), response-format negotiation, retries with backoff;
- ``llama_cpp_backend`` ("llama_cpp"): a local GGUF file through llama-cpp-python;
- ``prompts``: the paper's three prompts verbatim and the payload each stage sends;
- ``cache``: the content-addressed on-disk response cache;
- ``accounting``: per-stage calls, tokens, latency, cost, cache hits, repairs, fallbacks;
- ``responses``: the response schemas the stages ask models for;
- ``stage``: the repair/fallback contract shared by the model-backed stages.

Nothing here imports ``openai`` or ``llama_cpp`` until a backend makes its first call.
"""
