# Any OpenAI-compatible server: vLLM or SGLang servers, llama.cpp, Ollama, hosted APIs.
backend: openai
model: null                        # the model name the server knows; required
base_url: http://127.0.0.1:8000/v1 # as an OpenAI client takes it; /chat/completions is added. A list of URLs
                                   # is one pool of servers of the model: requests spread over them, a failed
                                   # one is retried on another (docs/llm-backends.md#many-servers)
api_key_env: OPENAI_API_KEY        # environment variable holding the key (may be unset for local servers)
concurrency: 8                     # requests in flight at once, over all servers of base_url
concurrency_per_server: null       # the most in flight on one server (null: no bound but concurrency); speed only
timeout: 600                       # seconds: the whole request's deadline, from connect to the answer's end
read_timeout: 120                  # seconds: the longest silence from the server (with stream, between pieces)
stream: true                       # the answer as server-sent events (false: one JSON body); speed only
max_retries: 4                     # extra tries on 429, 5xx, timeouts and dropped connections
retry_backoff: 1.0                 # seconds before the first retry, doubled for each next one
retry_backoff_max: 30.0            # longest wait between tries
record: null                       # a JSONL path: also append every answer to it, for llm=replay later
cache_dir: null                    # a folder: cache answers on disk, one JSON file per request
chat_template_kwargs: {}     # extra apply_chat_template arguments, e.g. {enable_thinking: false} (Qwen3)
sampling:
  temperature: 0.0   # 0: greedy
  top_p: 1.0
  max_new_tokens: 512
  seed: 0            # sent per request; the k-th copy of one chat in a batch gets seed + k
  stop: []           # answers are cut before the first of these strings
  top_k: 0           # sample among the k likeliest tokens (0: no cut)
  min_p: 0.0         # drop tokens below min_p x the likeliest one's probability (0: no cut)
